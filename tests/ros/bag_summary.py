#!/usr/bin/python3
"""Prints a ROS 1 bag's content as JSON with ROS's own Python reader (python3-rosbag), the
independent check of the bags quadtrack writes:
{"topics": {NAME: {"type": T, "count": N, "stamps": [header ns...], "seqs": [header seq...], "record": [ns...]}}}
"""
import json
import sys

import rosbag


def main():
    topics = {}
    with rosbag.Bag(sys.argv[1]) as bag:
        info = bag.get_type_and_topic_info().topics
        for name, topic_info in info.items():
            topics[name] = {"type": topic_info.msg_type, "count": topic_info.message_count, "stamps": [], "seqs": [],
                            "record": []}
        for name, message, t in bag.read_messages():
            entry = topics[name]
            header = getattr(message, "header", None)
            entry["stamps"].append(header.stamp.to_nsec() if header is not None else None)
            entry["seqs"].append(header.seq if header is not None else None)
            entry["record"].append(t.to_nsec())
    json.dump({"topics": topics}, sys.stdout)


if __name__ == "__main__":
    main()
