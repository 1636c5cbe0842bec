#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""tools/viewer/run_loader.py against the runs of make_test_runs.py, each figure cross-checked with the CSV files
read here on their own (csv.DictReader), and against broken directories made here.
The flight-log part compares the joint positions and obstacle centres the loader put in the frames with the C++
reader's CSV (strider-log csv --stream joints / truth), not with the Python reader the loader uses.
usage: loader_test.py REPO_ROOT DATA_DIR STRIDER_LOG"""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT, DATA, STRIDER_LOG = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(ROOT, "tools", "viewer"))
import run_loader  # noqa: E402

RUN = os.path.join(DATA, "run")
URDF = os.path.join(ROOT, "firmware", "robot", "draco3.urdf")


def Text(path):
    with open(path) as f:
        return f.read()


def Rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class ModelTest(unittest.TestCase):
    def test_every_joint_and_collision_primitive_of_the_urdf(self):
        m = run_loader.LoadModel(URDF)
        text = Text(URDF)
        self.assertEqual(len(m["joint_names"]), len(re.findall(r'type="revolute"', text)))
        self.assertEqual(len(m["joint_names"]), 27)
        self.assertEqual(sum(len(lk["collisions"]) for lk in m["links"]), text.count("<collision>"))
        self.assertEqual(m["root"], "torso_link")
        # The project's joint table order (control/core/robot_dims.hpp kJointNames) is the URDF's.
        self.assertEqual(m["joint_names"][:7], ["l_hip_ie", "l_hip_aa", "l_hip_fe", "l_knee_fe_jp", "l_knee_fe_jd",
                                                "l_ankle_fe", "l_ankle_ie"])

    def test_unknown_geometry_is_an_error_naming_the_link(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "bad.urdf")
            with open(p, "w") as f:
                f.write('<robot name="x"><link name="base"><collision><geometry><mesh filename="a.stl"/></geometry>'
                        '</collision></link></robot>')
            with self.assertRaisesRegex(run_loader.LoadError, "link base.*'mesh' is not box, sphere or cylinder"):
                run_loader.LoadModel(p)


class RunTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.replay = run_loader.LoadRun(RUN)
        cls.log = Rows(os.path.join(RUN, "log.csv"))
        cls.timing = Rows(os.path.join(RUN, "timing.csv"))

    def test_frames_sample_every_tenth_tick(self):
        frames = self.replay["frames"]
        self.assertEqual(self.replay["frame_rate_hz"], 100)
        self.assertEqual(len(frames), math.ceil(len(self.log) / 10))
        for k in (0, 123, len(frames) - 1):
            row = self.log[10 * k]
            f = frames[k]
            self.assertAlmostEqual(f["t"], float(row["t"]), places=6)
            # Simulation: the ground-truth base position, the estimated orientation.
            for got, key in zip(f["base"], ["true_x", "true_y", "true_z", "roll", "pitch", "yaw"]):
                self.assertAlmostEqual(got, float(row[key]), places=4)
            self.assertAlmostEqual(f["feet"][1][0], float(row["true_rfoot_x"]), places=4)
            self.assertEqual(f["stance"], [int(row["stance_l"]), int(row["stance_r"])])

    def test_every_solve_is_an_event_with_its_time(self):
        mpc = [e for f in self.replay["frames"] for e in f["mpc"]]
        solved = [r for r in self.log if r["mpc_solved"] == "1"]
        self.assertEqual(len(mpc), len(solved))
        self.assertGreater(len(mpc), 10)
        by_cycle = {r["cycle"]: r for r in self.timing}
        for e, r in zip(mpc, solved):
            self.assertAlmostEqual(e[0], float(r["t"]), places=4)
            self.assertAlmostEqual(e[1], float(by_cycle[r["cycle"]]["mpc_solve_ms"]), places=3)
        planner = [e for f in self.replay["frames"] for e in f["planner"]]
        self.assertEqual(len(planner), sum(r["planner_ran"] == "1" for r in self.log))

    def test_tick_time_is_the_maximum_over_the_frame(self):
        f = self.replay["frames"][42]
        window = self.timing[420:430]
        self.assertAlmostEqual(f["tick_us"], max(float(r["tick_us"]) for r in window), places=1)

    def test_actual_steps_lie_on_planned_ones(self):
        planned = [s for s in Rows(os.path.join(RUN, "footsteps.csv")) if s["kind"] == "planned"]
        actual = self.replay["footsteps"]["actual"]
        self.assertGreater(len(actual), 3)
        for s in actual:  # each stance phase stood on a planned foothold of the same foot (within 3 cm)
            d = min(math.dist(s["xyz"][:2], [float(p["x"]), float(p["y"])]) for p in planned
                    if int(p["foot"]) == s["foot"])
            self.assertLess(d, 0.03, s)

    def test_obstacle_shape_and_notes(self):
        self.assertEqual(self.replay["obstacle_shapes"], [{"index": 0, "shape": "sphere", "size": [0.3, 0.0, 0.0]}])
        self.assertIn("measured joint positions (flight log log-000000.sfl)", self.replay["shown"]["joints"])
        f = self.replay["frames"][300]
        self.assertEqual(f["obstacles"], [[float(self.log[3000]["o0_x"]), float(self.log[3000]["o0_y"]),
                                           float(self.log[3000]["o0_z"])]])
        self.assertAlmostEqual(f["clearance"], float(self.log[3000]["clearance"]), places=4)

    def test_no_flight_log_draws_the_nominal_posture_and_says_so(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(RUN, "log.csv")) as f:
                lines = f.readlines()[:300]
            with open(os.path.join(d, "log.csv"), "w") as f:
                f.writelines(lines)
            replay = run_loader.LoadRun(d)
            self.assertRegex(replay["shown"]["joints"], r"^nominal standing posture \(no flight log")
            self.assertTrue(all(f["q"] is None for f in replay["frames"]))
            self.assertEqual(replay["log_notes"], [])

    def test_json_is_strict(self):  # NaN is not JSON: the page's JSON.parse would refuse it
        json.dumps(self.replay, allow_nan=False)

    def test_estimate_only_run_draws_the_estimate(self):  # strider-fw: no ground truth (zeros)
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(RUN, "log.csv")) as f:
                rows = list(csv.reader(f))
            truth = [i for i, n in enumerate(rows[0]) if n.startswith("true_")]
            for r in rows[1:]:
                for i in truth:
                    r[i] = "0"
            with open(os.path.join(d, "log.csv"), "w", newline="") as f:
                csv.writer(f).writerows(rows[:200])
            replay = run_loader.LoadRun(d)
            self.assertIn("estimated", replay["shown"]["base"])
            self.assertAlmostEqual(replay["frames"][5]["base"][0], float(rows[51][rows[0].index("est_x")]), places=4)
            self.assertIsNone(replay["frames"][5]["est_error"])
            self.assertEqual(replay["footsteps"]["nominal"], [])


class BadInputTest(unittest.TestCase):
    def test_neither_run_nor_campaign(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaisesRegex(run_loader.LoadError, "neither a run directory.*nor a campaign"):
                run_loader.Classify(d)
        with self.assertRaisesRegex(run_loader.LoadError, "is not a directory"):
            run_loader.Classify(os.path.join(DATA, "no-such-dir"))

    def test_missing_column_and_short_line_are_named(self):
        with tempfile.TemporaryDirectory() as d:
            lines = Text(os.path.join(RUN, "log.csv")).splitlines()[:5]
            with open(os.path.join(d, "log.csv"), "w") as f:
                f.write("\n".join([lines[0].replace("fz_l", "fzl")] + lines[1:]) + "\n")
            with self.assertRaisesRegex(run_loader.LoadError, "log.csv: missing column\\(s\\) fz_l"):
                run_loader.LoadRun(d)
            with open(os.path.join(d, "log.csv"), "w") as f:
                f.write("\n".join(lines[:3] + [lines[3].rsplit(",", 1)[0]]) + "\n")
            with self.assertRaisesRegex(run_loader.LoadError, "line 4 has"):
                run_loader.LoadRun(d)

    def test_rate_out_of_range(self):
        with self.assertRaisesRegex(run_loader.LoadError, "--rate-hz must be in"):
            run_loader.LoadRun(RUN, rate_hz=0)


def CsvOf(run_dir, stream):
    """strider-log csv RUN --stream STREAM (the C++ reader) as {cycle: row}."""
    text = subprocess.run([STRIDER_LOG, "csv", run_dir, "--stream", stream], check=True, capture_output=True,
                          text=True, timeout=30).stdout
    return {int(r["cycle"]): r for r in csv.DictReader(text.splitlines())}


class FlightLogTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.replay = run_loader.LoadRun(RUN)
        cls.joints = CsvOf(RUN, "joints")

    def test_every_urdf_joint_is_driven_and_each_knee_drives_both_hinges(self):
        h = self.replay
        self.assertEqual(h["q_joints"], list(run_loader.LOG_JOINTS))
        names = h["model"]["joint_names"]
        self.assertEqual(len(h["q_map"]), 27)
        self.assertNotIn(-1, h["q_map"])  # all 27 URDF joints from the 25 log columns
        for side in "lr":
            k = h["q_joints"].index(side + "_knee_fe_jd")
            self.assertEqual(h["q_map"][names.index(side + "_knee_fe_jp")], k)
            self.assertEqual(h["q_map"][names.index(side + "_knee_fe_jd")], k)
        for i, n in enumerate(names):  # every other joint: the log column of the same name
            if "knee" not in n:
                self.assertEqual(h["q_joints"][h["q_map"][i]], n)

    def test_joint_positions_are_the_logged_ones_at_every_frame(self):
        h = self.replay
        unit = h["q_unit"]
        moved = 0.0
        for f in h["frames"]:
            row = self.joints[f["cycle"]]
            self.assertEqual(len(f["q"]), 25)
            for name, v in zip(h["q_joints"], f["q"]):
                self.assertLessEqual(abs(v * unit - float(row["q_" + name])), 0.5 * unit + 1e-9, (f["t"], name))
        knee = h["q_joints"].index("l_knee_fe_jd")
        walk = [f["q"][knee] * unit for f in h["frames"] if f["mode"] == 3]
        moved = max(walk) - min(walk)
        self.assertGreater(moved, 0.15)  # the knee bends by more than 0.15 rad while walking

    def test_every_obstacle_from_the_flight_log(self):
        three = os.path.join(DATA, "three")
        replay = run_loader.LoadRun(three)
        truth = CsvOf(three, "truth")
        self.assertIn("every obstacle", replay["shown"]["obstacles"])
        self.assertEqual(len(replay["obstacle_shapes"]), 3)
        for f in replay["frames"][::20] + replay["frames"][-1:]:
            row = truth[f["cycle"]]
            self.assertEqual(f["obstacle_count"], 3)
            self.assertEqual(len(f["obstacles"]), 3)  # log.csv has two
            for i, p in enumerate(f["obstacles"]):
                for a, v in zip("xyz", p):
                    self.assertAlmostEqual(v, float(row["o%d_%s" % (i, a)]), places=4)

    def Damaged(self, damage):
        """LoadRun of a copy of the run whose log-000000.sfl went through damage(bytes) -> bytes."""
        d = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, d)
        for n in os.listdir(RUN):
            if os.path.isfile(os.path.join(RUN, n)):
                shutil.copy(os.path.join(RUN, n), d)
        with open(os.path.join(RUN, "log-000000.sfl"), "rb") as f:
            data = damage(f.read())
        with open(os.path.join(d, "log-000000.sfl"), "wb") as f:
            f.write(data)
        return run_loader.LoadRun(d)

    def test_torn_log_keeps_what_reads_and_says_so(self):
        replay = self.Damaged(lambda b: b[:len(b) // 2])
        self.assertIn("measured joint positions", replay["shown"]["joints"])
        notes = " ".join(replay["log_notes"])
        self.assertIn("torn tail", notes)
        self.assertRegex(notes, r"\d+ of %d frames have no joint record" % len(replay["frames"]))
        have = [f["q"] is not None for f in replay["frames"]]
        self.assertTrue(have[0] and not have[-1])
        self.assertEqual(have, sorted(have, reverse=True))  # a prefix reads
        for f in replay["frames"][:sum(have)]:
            self.assertEqual(f["q"][3], round(float(self.joints[f["cycle"]]["q_l_knee_fe_jd"]) / replay["q_unit"]))

    def test_corrupt_block_is_skipped_and_reported(self):
        def flip(b):
            b = bytearray(b)
            for k in range(len(b) // 3, len(b) // 3 + 64):
                b[k] ^= 0x5A
            return bytes(b)
        replay = self.Damaged(flip)
        notes = " ".join(replay["log_notes"])
        self.assertRegex(notes, r"bad block|resync")
        self.assertIsNotNone(replay["frames"][-1]["q"])  # the blocks after the damage read again
        json.dumps(replay, allow_nan=False)

    def test_garbage_log_falls_back_to_the_nominal_posture(self):
        replay = self.Damaged(lambda b: b"not a flight log" * 100)
        self.assertRegex(replay["shown"]["joints"], r"^nominal standing posture \(flight log without joint positions:"
                         r".*unreadable")
        self.assertTrue(all(f["q"] is None for f in replay["frames"]))
        self.assertEqual(len(replay["frames"][0]["obstacles"]), 1)  # log.csv's obstacles instead


class CampaignTest(unittest.TestCase):
    def test_failures_first_with_their_class(self):
        with tempfile.TemporaryDirectory() as d:
            def summary(**kw):
                s = {"fell": False, "collisions": 0, "goal_reached": True, "faults": []}
                s.update(kw)
                return s
            runs = [{"index": 0, "seed": 5, "success": True, "summary": summary()},
                    {"index": 1, "seed": 6, "success": False, "summary": summary(collisions=2)},
                    {"index": 2, "seed": 7, "success": False, "summary": summary(goal_reached=False),
                     "obstacles": [{"radius_m": 0.3, "entry_time_s": 2.5, "speed_mps": 0.4}]},
                    {"index": 3, "seed": 8, "success": False, "summary": None},
                    {"index": 4, "seed": 9, "success": False, "summary": summary(fell=True, collisions=1)},
                    {"index": 5, "seed": 9, "success": False, "failure_class": "slipped", "summary": summary()}]
            with open(os.path.join(d, "campaign.json"), "w") as f:
                json.dump({"name": "t", "kind": "obstacles", "runs": runs}, f)
            shutil.copytree(RUN, os.path.join(d, "runs", "2"))
            c = run_loader.LoadCampaign(d)
            self.assertEqual([r["index"] for r in c["runs"]], [1, 2, 3, 4, 5, 0])
            self.assertEqual([r["failure_class"] for r in c["runs"]],
                             ["collision", "goal not reached", "no summary (run did not finish)", "fell", "slipped",
                              ""])
            self.assertEqual([r["viewable"] for r in c["runs"]], [False, True, False, False, False, False])
            self.assertEqual(c["runs"][1]["parameters"]["radius_m"], [0.3])

    def test_outcome_taxonomy(self):  # strider-sim --campaign: "outcome" per run, read as the failure class
        with tempfile.TemporaryDirectory() as d:
            runs = [{"index": 0, "seed": 1, "success": True, "outcome": "success", "obstacle_count": 1,
                     "first_fault": None, "first_fault_s": None, "summary": {"fell": False}},
                    {"index": 1, "seed": 2, "success": False, "outcome": "contact", "fell": True, "contact": True,
                     "first_fault": "fall", "first_fault_s": 3.2, "summary": {"fell": True, "collisions": 1}},
                    {"index": 2, "seed": 3, "success": False, "outcome": "short_of_goal", "failure_class": "old",
                     "summary": {"fell": False, "goal_reached": False}}]
            with open(os.path.join(d, "campaign.json"), "w") as f:
                json.dump({"name": "t", "kind": "obstacles", "runs": runs}, f)
            c = run_loader.LoadCampaign(d)
            self.assertEqual([(r["index"], r["failure_class"]) for r in c["runs"]],
                             [(1, "contact"), (2, "short_of_goal"), (0, "")])
            self.assertEqual(c["runs"][0]["parameters"], {})  # taxonomy keys are results, not parameters

    def test_push_map_lists_its_run_directories(self):  # its campaign.json has cells, no run list
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "campaign.json"), "w") as f:
                json.dump({"name": "p", "kind": "push_map", "cells": []}, f)
            shutil.copytree(RUN, os.path.join(d, "runs", "0"))
            shutil.copytree(os.path.join(DATA, "fall"), os.path.join(d, "runs", "10"))
            os.makedirs(os.path.join(d, "runs", "2"))  # a run that left nothing
            c = run_loader.LoadCampaign(d)
            self.assertEqual([(r["index"], r["success"], r["failure_class"], r["viewable"]) for r in c["runs"]],
                             [(2, False, "no summary (run did not finish)", False), (10, False, "fell", True),
                              (0, True, "", True)])

    def test_test_campaign(self):
        c = run_loader.LoadCampaign(os.path.join(DATA, "campaign"))
        self.assertEqual([(r["index"], r["success"], r["failure_class"]) for r in c["runs"]],
                         [(1, False, "fell"), (0, True, "")])
        self.assertTrue(all(r["viewable"] for r in c["runs"]))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
