#!/usr/bin/python3
"""Writes a EuRoC ASL folder as a ROS 1 bag with ROS's own Python library (python3-rosbag),
as EuRoC's bags are laid out: the independent writer of quadtrack's bag tests.

  asl_to_bag.py ASL_FOLDER OUT.bag --images raw|compressed|mono16|none [--pgm DIR] [--gt TOPIC]
                [--gt-type transform|pose|point|odometry] [--no-imu]

raw and mono16 take the pixels from DIR/camN/<ns>.pgm (binary PGM, as the test decoded the
PNG files), mono16 scaled by 256; compressed stores the PNG files' bytes as they are.
"""
import argparse
import csv
import os

import genpy
import rosbag
from geometry_msgs.msg import PointStamped, PoseStamped, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CompressedImage, Image, Imu


def stamp(ns):
    return genpy.Time(ns // 1_000_000_000, ns % 1_000_000_000)


def rows(path):
    with open(path, newline="") as f:
        for row in csv.reader(f):
            if row and not row[0].startswith("#"):
                yield row


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    fields = data.split(maxsplit=4)
    assert fields[0] == b"P5" and fields[3] == b"255", path
    return int(fields[1]), int(fields[2]), fields[4]


def image_message(args, camera, ns, file_name):
    png = os.path.join(args.asl, "mav0", camera, "data", file_name)
    if args.images == "compressed":
        message = CompressedImage()
        message.format = "png"
        with open(png, "rb") as f:
            message.data = f.read()
    else:
        width, height, pixels = read_pgm(os.path.join(args.pgm, camera, f"{ns}.pgm"))
        message = Image(width=width, height=height)
        if args.images == "raw":
            message.encoding, message.step, message.data = "mono8", width, pixels
        else:
            message.encoding, message.step, message.is_bigendian = "mono16", 2 * width, 0
            wide = bytearray(2 * len(pixels))
            wide[1::2] = pixels  # little-endian p * 256
            message.data = bytes(wide)
    message.header.stamp = stamp(ns)
    message.header.frame_id = camera
    return message


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("asl")
    parser.add_argument("out")
    parser.add_argument("--images", choices=["raw", "compressed", "mono16", "none"], default="raw")
    parser.add_argument("--gt-type", choices=["transform", "pose", "point", "odometry"], default="transform")
    parser.add_argument("--pgm")
    parser.add_argument("--gt")
    parser.add_argument("--no-imu", action="store_true")
    args = parser.parse_args()
    mav0 = os.path.join(args.asl, "mav0")
    with rosbag.Bag(args.out, "w") as bag:
        for camera in ("cam0", "cam1") if args.images != "none" else ():
            for ns, file_name in rows(os.path.join(mav0, camera, "data.csv")):
                if not os.path.exists(os.path.join(mav0, camera, "data", file_name)):
                    continue  # the ASL reader counts such rows as missing; a bag has no such rows
                message = image_message(args, camera, int(ns), file_name)
                bag.write(f"/{camera}/image_raw", message, message.header.stamp)
        for row in rows(os.path.join(mav0, "imu0", "data.csv")) if not args.no_imu else ():
            message = Imu()
            message.header.stamp = stamp(int(row[0]))
            message.header.frame_id = "imu0"
            message.orientation_covariance[0] = -1.0
            w = [float(v) for v in row[1:4]]
            a = [float(v) for v in row[4:7]]
            message.angular_velocity.x, message.angular_velocity.y, message.angular_velocity.z = w
            message.linear_acceleration.x, message.linear_acceleration.y, message.linear_acceleration.z = a
            bag.write("/imu0", message, message.header.stamp)
        if args.gt:
            for row in rows(os.path.join(mav0, "state_groundtruth_estimate0", "data.csv")):
                message = ground_truth_message(args.gt_type, row)
                bag.write(args.gt, message, message.header.stamp)


def ground_truth_message(kind, row):
    """A ground-truth row (ns, p, q w x y z, ...) as a message of `kind`."""
    position = [float(v) for v in row[1:4]]
    w, x, y, z = (float(v) for v in row[4:8])
    if kind == "transform":
        message = TransformStamped(child_frame_id="body")
        t, q = message.transform.translation, message.transform.rotation
    elif kind == "pose":
        message = PoseStamped()
        t, q = message.pose.position, message.pose.orientation
    elif kind == "odometry":
        message = Odometry(child_frame_id="body")
        t, q = message.pose.pose.position, message.pose.pose.orientation
    else:
        message = PointStamped()
        t, q = message.point, None
    t.x, t.y, t.z = position
    if q is not None:
        q.w, q.x, q.y, q.z = w, x, y, z
    message.header.stamp = stamp(int(row[0]))
    message.header.frame_id = "world"
    return message

if __name__ == "__main__":
    main()
