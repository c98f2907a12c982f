#!/usr/bin/env python3
"""grasp_bench --transport ros: the in-process trial and the same trial through the full stack.

Started by bench_transport_ros.test beside a lockstep stack. Runs grasp_bench twice (in-process,
then --transport ros) on box2 / optimal / robust / seed 1 and compares the trials.csv rows.
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

PKG = "robust_grasp_primitive"


def run_bench(out_dir, *extra):
    cmd = ["rosrun", PKG, "grasp_bench", "--object", "box2", "--condition", "optimal",
           "--controller", "robust", "--trials", "1", "--seed", "1", "--no-plots",
           "--out", out_dir] + list(extra)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, timeout=500)
    return proc.returncode, proc.stdout


def read_rows(out_dir):
    with open(os.path.join(out_dir, "trials.csv")) as f:
        return list(csv.DictReader(f))


class BenchTransportRos(unittest.TestCase):
    def test_same_trial_in_process_and_through_the_stack(self):
        tmp = tempfile.mkdtemp(prefix="rgp_bench_ros_")
        inproc, ros_dir = os.path.join(tmp, "inprocess"), os.path.join(tmp, "ros")
        rc, out = run_bench(inproc)
        self.assertEqual(rc, 0, out)
        rc, out = run_bench(ros_dir, "--transport", "ros")
        self.assertEqual(rc, 0, out)
        a, b = read_rows(inproc), read_rows(ros_dir)
        self.assertEqual(len(a), 1, a)
        self.assertEqual(len(b), 1, b)
        a, b = a[0], b[0]
        for key in ("object", "condition", "controller", "trial", "seed"):
            self.assertEqual(a[key], b[key], key)
        self.assertEqual(b["outcome"], a["outcome"], out)
        self.assertEqual(b["success"], a["success"], out)
        self.assertEqual(b["success"], "1", out)
        # The same trial, tick for tick (1 ms lockstep, every stream bit-exact over LCM and
        # ROS): every correction and reflex count equal, lifted at the same sim time to the
        # resolution of the object frame on tf (100 Hz), judged after the same 10 s hold.
        for key in ("y_corrections", "z_corrections", "parallel_retries", "centring_moves",
                    "regrasps", "reflex_object_lost", "reflex_adduction",
                    "reflex_finger_missed", "table_retreats", "force_reliefs"):
            self.assertEqual(b[key], a[key], key)
        self.assertAlmostEqual(float(b["time_to_lift_s"]), float(a["time_to_lift_s"]),
                               delta=0.0101)
        self.assertAlmostEqual(float(b["sim_time_s"]), float(a["sim_time_s"]), delta=0.0101)
        self.assertAlmostEqual(float(b["peak_commanded_force_n"]),
                               float(a["peak_commanded_force_n"]), delta=1e-3)
        # What the full stack cannot show is marked, not made up.
        self.assertEqual(b["max_true_force_n"], "-1.0000")
        self.assertEqual(b["max_sustained_true_force_n"], "-1.0000")
        self.assertEqual(b["sim_params_hash"], "0000000000000000")

    def test_refuses_what_cannot_reach_the_stack(self):
        tmp = tempfile.mkdtemp(prefix="rgp_bench_ros_refuse_")
        for extra in (["--jobs", "2"], ["--faults", "drop=0.1@*"],
                      ["--set", "robust.align_about_x=true"], ["--no-weld"]):
            rc, out = run_bench(tmp, "--transport", "ros", *extra)
            self.assertEqual(rc, 2, " ".join(extra) + ": " + out)
            self.assertIn("--transport ros", out, out)


if __name__ == "__main__":
    rospy.init_node("bench_transport_ros_test", anonymous=True)
    rostest.rosrun(PKG, "bench_transport_ros", BenchTransportRos, sys.argv)
