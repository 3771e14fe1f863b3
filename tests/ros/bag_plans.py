#!/usr/bin/python3
"""Prints the plans in a bag the node's outputs were recorded to, as JSON, read with ROS's own
Python reader (python3-rosbag): each nav_msgs/Path on PATH_TOPIC, each
visualization_msgs/MarkerArray on CORRIDOR_TOPIC (its CUBE markers as boxes), and each
geometry_msgs/PoseWithCovarianceStamped on TARGET_TOPIC (its covariance), by header stamp:
{"paths": [{"stamp": ns, "points": [[x, y, z], ...]}],
 "corridors": [{"stamp": ns, "boxes": [{"min": [x, y, z], "max": [x, y, z]}, ...]}],
 "targets": [{"stamp": ns, "covariance": [36 values, row-major]}]}
usage: bag_plans.py BAG PATH_TOPIC CORRIDOR_TOPIC TARGET_TOPIC
"""
import json
import sys

import rosbag

# visualization_msgs/Marker's type CUBE and action ADD (its Python module need not be installed).
CUBE, ADD = 1, 0


def box_of(marker):
    center = [marker.pose.position.x, marker.pose.position.y, marker.pose.position.z]
    half = [marker.scale.x / 2.0, marker.scale.y / 2.0, marker.scale.z / 2.0]
    return {"min": [c - h for c, h in zip(center, half)], "max": [c + h for c, h in zip(center, half)]}


def main():
    bag_file, path_topic, corridor_topic, target_topic = sys.argv[1:5]
    paths, corridors, targets = [], [], []
    with rosbag.Bag(bag_file) as bag:
        for topic, message, _ in bag.read_messages(topics=[path_topic, corridor_topic, target_topic]):
            if topic == target_topic:
                targets.append({"stamp": message.header.stamp.to_nsec(), "covariance": list(message.pose.covariance)})
                continue
            if topic == path_topic:
                points = [[p.pose.position.x, p.pose.position.y, p.pose.position.z] for p in message.poses]
                paths.append({"stamp": message.header.stamp.to_nsec(), "points": points})
                continue
            cubes = [m for m in message.markers if m.type == CUBE and m.action == ADD]
            if cubes:
                corridors.append({"stamp": cubes[0].header.stamp.to_nsec(), "boxes": [box_of(m) for m in cubes]})
    json.dump({"paths": paths, "corridors": corridors, "targets": targets}, sys.stdout)


if __name__ == "__main__":
    main()
