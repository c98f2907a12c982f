#!/usr/bin/python3
"""Preemption storm against the full stack (grasp_sim lockstep -> LCM -> lcm_bridge ->
grasp_primitive_node -> back), driven by Debian's stock python3-actionlib ActionClient.

N sequences, each: send a goal (random ROBUST/NAIVE, random force in [force_min, force_max] N,
a short goal timeout; now and then an invalid goal), wait a random 0..max_delay s of sim time,
then either cancel it, preempt it with a new goal (from the same or from a second client), or
let it run to its own end. Now and then, with no goal running, the scene is reset through the
bridge's sim/control (PAUSE, RESET, RESUME).

Checked for every goal:
  - it reaches a terminal state within a sim-time and a wall-time bound (else: a hang, printed
    with the goal's history);
  - its outcome is consistent: INVALID_GOAL for an invalid goal; PREEMPTED (or RECALLED, when
    the server had not taken it yet) after a cancel or a newer goal, unless it had already ended
    on its own before that (its sim end time before the cancel's);
  - no goal is LOST.
Checked on every hand/command: no finger driven (POSITION or VELOCITY) with a torque limit above
the torque equivalent of the force limit of the goal that sent it (0 = the hardware maximum
counts as infinite). The goal is found by the command's stamp: the node's first feedback of a
goal carries its start time and the result's duration its end (see check_commands()). The bound the controllers promise (RobustController::
forceCapTorque / goalTorqueCap, NaiveController torque_limit_nm_): F * lever * distal_drive_ratio
with the lever at most distal_length_m (0.058 m), or F * proximal_length_m (0.070 m) for a finger
not broken away; the check uses the larger of the two, F * max(0.058 * 125/93.75, 0.070).
Memory: VmRSS of grasp_primitive_node (pid from its own XML-RPC getPid on this test's master)
after a warm-up and at the end; growth must stay below rss_limit_kb or rss_limit_frac.

Goal timeouts are short (1-3 s of sim time) so that a goal left to run ends soon; a fraction
late_frac of the goals gets 4..late_max_s and is mostly stopped late (in the close, the force
adaptation or the lift) instead of within max_delay_s.

Parameters (~): sequences (50), seed (1), warmup (20), max_delay_s (3.0), reset_every (15, mean
sequences between resets), invalid_frac (0.08), late_frac (0.1), late_max_s (15), force_min /
force_max (2 / 15 N), rss_limit_kb (5120) / rss_limit_frac (0.10), summary_path ("" = none),
bound_scale (1.0; below 1 the force check must fire: a self-check of the check).
"""
import collections
import itertools
import json
import math
import os
import random
import sys
import threading
import time
import unittest

try:
    from xmlrpc.client import ServerProxy
except ImportError:  # pragma: no cover
    from xmlrpclib import ServerProxy

import actionlib
import rosgraph
import rosnode
import rospy
import rostest
from actionlib import CommState
from actionlib_msgs.msg import GoalID, GoalStatus

from robust_grasp_primitive.msg import (GraspPrimitiveAction, GraspPrimitiveActionFeedback,
                                        GraspPrimitiveGoal, GraspPrimitiveResult,
                                        HandCommandStamped)
from robust_grasp_primitive.srv import SimControl, SimControlRequest

PKG = "robust_grasp_primitive"
NODE = "/grasp_primitive_node"

# Hand geometry (core/hand_geometry.h) and the hand's force limit (config/grasp_primitive.yaml).
DISTAL_LENGTH_M = 0.058
PROXIMAL_LENGTH_M = 0.070
DISTAL_DRIVE_RATIO = 125.0 / 93.75
HAND_MAX_FORCE_N = 15.0
LEVER_BOUND_M = max(DISTAL_LENGTH_M * DISTAL_DRIVE_RATIO, PROXIMAL_LENGTH_M)
TORQUE_EPS = 1e-9

SERVER_WAIT_S = 90.0        # wall: start-up on a loaded host
SIM_START_WAIT_S = 60.0     # wall: first /clock
TERMINAL_WALL_S = 60.0      # wall: any goal must end within this after its last action
PREEMPT_SIM_S = 1.0         # sim: after a cancel / newer goal the old one ends within this
RUN_SIM_MARGIN_S = 2.0      # sim: a goal left to run ends within its timeout + this
SOURCE_GRACE_S = 10.0       # wall: a goal's commands may still arrive this long after its end
CHECK_DELAY_S = 1.0         # wall: a command is checked once its goal's first feedback is in
STAMP_EPS_S = 1e-6
CANCEL_RACE_SIM_S = 0.5     # sim: slack of "it had ended before the cancel" (/clock lag)

TERMINAL_STATES = (GoalStatus.PREEMPTED, GoalStatus.SUCCEEDED, GoalStatus.ABORTED,
                   GoalStatus.REJECTED, GoalStatus.RECALLED)
STATE_NAMES = {v: k for k, v in vars(GoalStatus).items() if k.isupper() and isinstance(v, int)}
OUTCOME_NAMES = {v: k for k, v in vars(GraspPrimitiveResult).items()
                 if k.isupper() and isinstance(v, int)}

# Scenes for a RESET: object, its centre height on the table (m), its top (m).
SCENES = [("box2", 0.0175, 0.035), ("box1", 0.0475, 0.095), ("box4", 0.0225, 0.045)]


BOUND_SCALE = [1.0]         # ~bound_scale < 1: a self-check that the force check fires


def torque_bound(force_n):
    return force_n * LEVER_BOUND_M * BOUND_SCALE[0]


_goal_counter = itertools.count()


def wall_goal_id():
    """Goal ids stamped in wall time: sim time goes back to 0 at every RESET, and
    SimpleActionServer cancels a goal stamped older than the last one it took."""
    now = time.time()
    return GoalID(id="storm-%d-%.6f" % (next(_goal_counter), now), stamp=rospy.Time.from_sec(now))


class Goal(object):
    def __init__(self, gid, seq, client, goal, invalid, sim_s):
        self.gid = gid
        self.seq = seq
        self.client = client
        self.goal = goal
        self.invalid = invalid
        self.force = goal.max_finger_force
        self.sent_wall = time.time()
        self.sent_sim = sim_s
        self.gh = None
        self.goal_id = None
        self.action = None          # 'cancel', 'new_goal', 'new_goal_other', 'run'
        self.stop_wall = None       # cancel / newer goal sent
        self.stop_sim = None
        self.stop_phase = None      # last phase in the feedback when it was stopped
        self.done_wall = None
        self.done_sim = None
        self.state = None
        self.result = None
        self.text = ""
        self.history = []           # (wall, sim, event)
        self.phases = []
        self.max_fb_force = 0.0     # largest fingertip force estimate in the feedback
        self.max_fb_at = ""

    def note(self, sim_s, event):
        self.history.append((time.time(), sim_s, event))

    def describe(self):
        g = self.goal
        lines = ["goal %d (sequence %d, client %d): %s force %.2f N timeout %.2f s%s, action %s" %
                 (self.gid, self.seq, self.client,
                  "NAIVE" if g.controller == GraspPrimitiveGoal.NAIVE else
                  ("ROBUST" if g.controller == GraspPrimitiveGoal.ROBUST else
                   "controller=%d" % g.controller),
                  self.force, g.timeout, " INVALID" if self.invalid else "", self.action)]
        t0 = self.sent_wall
        for w, s, e in self.history:
            lines.append("  wall +%.3f s  sim %.3f s  %s" % (w - t0, s, e))
        lines.append("  phases: %s" % " ".join(self.phases[-12:]))
        return "\n".join(lines)


class Storm(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("preemption_storm", anonymous=True)
        p = lambda n, d: rospy.get_param("~" + n, d)
        cls.sequences = int(p("sequences", 50))
        cls.seed = int(p("seed", 1))
        cls.warmup = int(p("warmup", 20))
        cls.max_delay = float(p("max_delay_s", 3.0))
        cls.reset_every = float(p("reset_every", 15.0))
        cls.invalid_frac = float(p("invalid_frac", 0.08))
        cls.late_frac = float(p("late_frac", 0.1))
        cls.late_max = float(p("late_max_s", 15.0))
        cls.force_min = float(p("force_min", 2.0))
        cls.force_max = float(p("force_max", 15.0))
        cls.rss_limit_kb = float(p("rss_limit_kb", 5 * 1024))
        cls.rss_limit_frac = float(p("rss_limit_frac", 0.10))
        cls.summary_path = str(p("summary_path", ""))
        BOUND_SCALE[0] = float(p("bound_scale", 1.0))
        cls.rng = random.Random(cls.seed)

        cls.lock = threading.Lock()
        cls.goals = []
        cls.force_checks = 0
        cls.force_violations = []
        cls.max_torque = 0.0
        cls.max_ratio = 0.0           # largest torque limit / bound of its goal(s)
        cls.max_ratio_msg = ""
        cls.hold_only = 0
        cls.no_source = 0           # driven commands no goal's sim interval explains
        cls.wall_only = 0           # ... explained only by the wall-time window
        cls.multi_source = 0        # ... in the interval of more than one goal (boundary ticks)
        cls.pending_cmds = []       # (received wall, stamp, [(finger, mode, limit)])
        cls.start_stamp = {}        # goal id -> sim time the node started it (first feedback)

        cls.clients = []
        for _ in range(2):
            c = actionlib.ActionClient("grasp_primitive", GraspPrimitiveAction)
            c.manager._generate_id = wall_goal_id
            cls.clients.append(c)
        for c in cls.clients:
            assert cls._wait_server(c), "no action server"
        rospy.Subscriber("hand/command", HandCommandStamped, cls._on_hand, queue_size=1000,
                         tcp_nodelay=True)
        # Every goal's feedback (not filtered by client): the first one is published when the
        # node starts the goal, stamped with its start time (the result's duration gives the end).
        rospy.Subscriber("grasp_primitive/feedback", GraspPrimitiveActionFeedback, cls._on_fb,
                         queue_size=1000)
        rospy.wait_for_service("sim/control", SERVER_WAIT_S)
        cls.control = rospy.ServiceProxy("sim/control", SimControl)

    @classmethod
    def _wait_server(cls, client):
        end = time.time() + SERVER_WAIT_S
        while time.time() < end and not rospy.is_shutdown():
            if client.wait_for_server(rospy.Duration(0.5)):
                return True
        return False

    # ---- helpers ----
    @staticmethod
    def sim():
        return rospy.get_rostime().to_sec()

    @classmethod
    def _on_fb(cls, m):
        with cls.lock:
            cls.start_stamp.setdefault(m.status.goal_id.id, m.feedback.wrist.header.stamp.to_sec())

    @classmethod
    def _on_hand(cls, m):
        modes = bytearray(m.finger_mode)
        limits = list(m.finger_torque_limit_nm) or [0.0] * len(modes)
        driven = [(f, mode, limits[f] if f < len(limits) else 0.0) for f, mode in enumerate(modes)
                  if mode in (HandCommandStamped.FINGER_POSITION,
                              HandCommandStamped.FINGER_VELOCITY)]
        with cls.lock:
            if not driven:
                cls.hold_only += 1   # HOLD: the worm gear holds; the limit drives nothing
                return
            cls.pending_cmds.append((time.time(), m.header.stamp.to_sec(), driven))

    @classmethod
    def check_commands(cls, final=False):
        """Checks the driven hand commands received more than CHECK_DELAY_S ago. The source of
        a command stamped s, received at wall time w: a valid goal sent before w, ended (as the
        client saw it) at most SOURCE_GRACE_S before w, and that the node ran at sim time s
        (start = its first feedback's stamp, end = start + result duration; a goal not started
        or not ended yet as far as the test knows counts as covering s). The torque limit may
        not exceed the bound of the largest force among the sources."""
        now = time.time()
        with cls.lock:
            ready = [c for c in cls.pending_cmds if final or c[0] < now - CHECK_DELAY_S]
            cls.pending_cmds = [c for c in cls.pending_cmds
                                if not (final or c[0] < now - CHECK_DELAY_S)]
            goals = list(cls.goals)
            starts = dict(cls.start_stamp)
        for recv, stamp, driven in ready:
            window = [g for g in goals if not g.invalid and g.sent_wall <= recv and
                      (g.done_wall is None or recv <= g.done_wall + SOURCE_GRACE_S)]
            sources = []
            for g in window:
                t0 = starts.get(g.goal_id)
                if t0 is None:
                    if g.result is not None and g.state == GoalStatus.RECALLED:
                        continue            # never taken by the server
                    sources.append(g)       # start not known: it may be the source
                    continue
                if stamp < t0 - STAMP_EPS_S:
                    continue
                if g.result is not None and g.result.outcome != 0 and \
                        stamp > t0 + g.result.duration + STAMP_EPS_S:
                    continue
                sources.append(g)
            cls.force_checks += 1
            if not sources:
                if window:
                    cls.wall_only += 1
                    sources = window
                else:
                    cls.no_source += 1
            elif len(sources) > 1:
                cls.multi_source += 1
            bound = max([torque_bound(g.force) for g in sources] or
                        [torque_bound(HAND_MAX_FORCE_N)])
            for f, mode, t in driven:
                eff = t if t > 0.0 else float("inf")   # 0 = the hardware maximum
                cls.max_torque = max(cls.max_torque, eff)
                if eff / bound > cls.max_ratio:
                    cls.max_ratio = eff / bound
                    cls.max_ratio_msg = "finger %d: %.4f N m vs %.4f N m (goals %s)" % (
                        f, eff, bound, [g.gid for g in sources])
                if eff > bound + TORQUE_EPS:
                    cls.force_violations.append(
                        "hand/command stamp %.3f: finger %d mode %d torque limit %.4f N m > "
                        "%.4f N m (its possible goals %s: %s N)" % (
                            stamp, f, mode, t, bound, [g.gid for g in sources],
                            [round(g.force, 3) for g in sources]))

    def _transition(self, rec, gh):
        s = self.sim()
        cs = gh.get_comm_state()
        st = gh.get_goal_status()
        with self.lock:
            rec.note(s, "comm %s status %s" % (CommState.to_string(cs), STATE_NAMES.get(st, st)))
            if cs == CommState.DONE and rec.done_wall is None:
                rec.done_wall = time.time()
                rec.done_sim = s
                rec.state = gh.get_terminal_state()
                rec.result = gh.get_result()
                rec.text = gh.get_goal_status_text()
                if rec.result is not None:
                    rec.note(s, "result %s: %s (duration %.3f)" % (
                        OUTCOME_NAMES.get(rec.result.outcome, rec.result.outcome),
                        rec.result.message, rec.result.duration))

    def _feedback(self, rec, gh, fb):
        with self.lock:
            if not rec.phases or rec.phases[-1] != fb.phase:
                rec.phases.append(fb.phase)
            m = max(fb.fingertip_forces)
            if m > rec.max_fb_force:
                rec.max_fb_force = m
                rec.max_fb_at = "%s at %.3f s" % (fb.phase, fb.elapsed)

    def make_goal(self, invalid):
        rng = self.rng
        scene = self.scene
        g = GraspPrimitiveGoal()
        g.start_pose.header.frame_id = "world"
        g.start_pose.pose.position.x = rng.uniform(-0.01, 0.01)
        g.start_pose.pose.position.y = rng.uniform(-0.01, 0.01)
        g.start_pose.pose.position.z = scene[2] + 0.05
        g.start_pose.pose.orientation.x = 1.0   # hand +Z down, hand Y across the object's X
        g.max_finger_force = round(rng.uniform(self.force_min, self.force_max), 3)
        g.preshape = GraspPrimitiveGoal.CYLINDRICAL
        g.controller = rng.choice((GraspPrimitiveGoal.ROBUST, GraspPrimitiveGoal.NAIVE))
        if g.controller == GraspPrimitiveGoal.NAIVE:
            g.approach_distance = 0.05 + rng.uniform(0.0, 0.02)
            g.pregrasp_aperture = 0.06 + rng.uniform(0.0, 0.04)
        g.timeout = round(rng.uniform(1.0, 3.0), 3)
        if rng.random() < self.late_frac:       # long enough to close, squeeze and lift
            g.timeout = round(rng.uniform(4.0, self.late_max), 3)
        if invalid:
            kind = rng.randrange(6)
            if kind == 0:
                g.max_finger_force = 0.0
            elif kind == 1:
                g.max_finger_force = HAND_MAX_FORCE_N + rng.uniform(1.0, 50.0)
            elif kind == 2:
                g.start_pose.pose.position.x = float("nan")
            elif kind == 3:
                g.start_pose.pose.orientation.x = 0.5
            elif kind == 4:
                g.controller = 9
            else:
                g.timeout = -1.0
        return g

    def send(self, seq, client, invalid):
        goal = self.make_goal(invalid)
        s = self.sim()
        rec = Goal(len(self.goals), seq, client, goal, invalid, s)
        with self.lock:
            self.goals.append(rec)
            rec.note(s, "sent")
        rec.gh = self.clients[client].send_goal(
            goal, transition_cb=lambda gh: self._transition(rec, gh),
            feedback_cb=lambda gh, fb: self._feedback(rec, gh, fb))
        rec.goal_id = rec.gh.comm_state_machine.action_goal.goal_id.id
        return rec

    def wait_sim(self, rec, delay):
        """Up to `delay` s of sim time after the goal was sent, or until it ended."""
        end_wall = time.time() + TERMINAL_WALL_S
        target = rec.sent_sim + delay
        while not rospy.is_shutdown() and time.time() < end_wall:
            if rec.done_wall is not None or self.sim() >= target:
                return
            time.sleep(0.002)

    def wait_done(self, rec, sim_limit):
        """Until the goal ends; False after TERMINAL_WALL_S of wall time or `sim_limit` s of sim
        time since its last action (the sim bound counts only while sim time advances)."""
        start_wall = time.time()
        start_sim = self.sim()
        while not rospy.is_shutdown():
            if rec.done_wall is not None:
                return True
            if time.time() - start_wall > TERMINAL_WALL_S:
                rec.note(self.sim(), "HANG: no terminal state after %.0f s of wall time" %
                         TERMINAL_WALL_S)
                return False
            if self.sim() - start_sim > sim_limit:
                rec.note(self.sim(), "HANG: no terminal state after %.2f s of sim time" % sim_limit)
                return False
            time.sleep(0.002)
        return False

    def stop(self, rec, how):
        rec.action = how
        rec.stop_wall = time.time()
        rec.stop_sim = self.sim()
        with self.lock:
            rec.stop_phase = rec.phases[-1] if rec.phases else "(not started)"
        rec.note(rec.stop_sim, how)

    def reset_scene(self):
        self.scene = self.rng.choice(SCENES)
        name, zc, top = self.scene
        before = self.sim()
        req = SimControlRequest(command=SimControlRequest.PAUSE)
        ok = self.control(req).success
        req = SimControlRequest(command=SimControlRequest.RESET)
        req.object_name = name
        req.object_pose.position.z = zc
        req.object_pose.orientation.w = 1.0
        req.reset_palm = True
        req.palm_pose.position.z = top + 0.05
        req.palm_pose.orientation.x = 1.0
        req.seed = self.rng.randrange(1, 1 << 30)
        ok = self.control(req).success and ok
        ok = self.control(SimControlRequest(command=SimControlRequest.RESUME)).success and ok
        self.assertTrue(ok, "sim/control PAUSE/RESET/RESUME refused")
        # Sim time restarts at 0: wait until /clock shows the new scene running.
        end = time.time() + SIM_START_WAIT_S
        went_back = before < 0.2
        while time.time() < end:
            s = self.sim()
            went_back = went_back or s < before - 0.1
            if went_back and s > 0.05:
                break
            time.sleep(0.005)
        self.resets += 1

    def node_rss_kb(self):
        with open("/proc/%d/status" % self.node_pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return -1

    def node_pid_from_master(self):
        master = rosgraph.Master(rospy.get_name())
        uri = rosnode.get_api_uri(master, NODE)
        self.assertTrue(uri, "no %s on this master (%s)" % (NODE, rosgraph.get_master_uri()))
        code, msg, pid = ServerProxy(uri).getPid(rospy.get_name())
        self.assertEqual(code, 1, msg)
        return int(pid)

    # ---- the storm ----
    def test_storm(self):
        rng = self.rng
        self.resets = 0
        self.scene = SCENES[0]
        wall0 = time.time()
        end = time.time() + SIM_START_WAIT_S
        while self.sim() <= 0.2 and time.time() < end:
            time.sleep(0.01)
        self.assertGreater(self.sim(), 0.2, "no /clock from the sim")
        self.node_pid = self.node_pid_from_master()
        rss = {"pid": self.node_pid, "at_start_of_run": self.node_rss_kb()}
        rss_trend = []
        hangs, inconsistent = [], []
        preempt_sim_max = 0.0
        wall_to_terminal_max = 0.0
        wall_to_terminal_max_gid = -1
        actions = collections.Counter()
        rec = None          # the goal running from the previous sequence (when preempted)
        for seq in range(self.sequences):
            if seq == self.warmup:
                rss["after_warmup"] = self.node_rss_kb()
                rss["warmup_sequences"] = self.warmup
            if seq % 50 == 0 and seq > 0:
                rss_trend.append((seq, self.node_rss_kb()))
                print("[storm] %d/%d sequences, %d goals, %.0f s, rss %d kB, force checks %d, "
                      "violations %d, hangs %d, inconsistent %d" %
                      (seq, self.sequences, len(self.goals), time.time() - wall0,
                       rss_trend[-1][1], self.force_checks, len(self.force_violations),
                       len(hangs), len(inconsistent)))
                sys.stdout.flush()
            if rec is None:
                if seq > 0 and rng.random() < 1.0 / max(1.0, self.reset_every):
                    self.reset_scene()
                client = rng.randrange(2)
                rec = self.send(seq, client, rng.random() < self.invalid_frac)
            cur = rec
            rec = None
            delay = rng.uniform(0.0, self.max_delay)
            if cur.goal.timeout > self.max_delay and rng.random() < 0.7:
                delay = rng.uniform(self.max_delay, cur.goal.timeout)   # late: in the close
            self.wait_sim(cur, delay)
            r = rng.random()
            if cur.invalid:
                how = "run"
            elif r < 0.35:
                how = "cancel"
            elif r < 0.55:
                how = "new_goal"
            elif r < 0.75:
                how = "new_goal_other"
            else:
                how = "run"
            actions[how] += 1
            nxt = None
            if how == "cancel":
                self.stop(cur, how)
                cur.gh.cancel()
            elif how in ("new_goal", "new_goal_other"):
                self.stop(cur, how)
                other = cur.client if how == "new_goal" else 1 - cur.client
                nxt = self.send(seq + 1, other, rng.random() < self.invalid_frac)
            else:
                cur.action = "run"
            if cur.invalid:
                limit = 1e9
            elif how == "run":
                limit = cur.goal.timeout + RUN_SIM_MARGIN_S
            else:
                limit = PREEMPT_SIM_S
            if not self.wait_done(cur, limit):
                hangs.append(cur)
                print("[storm] HANG\n" + cur.describe())
                # Leave nothing running into the next sequence.
                cur.gh.cancel()
                self.wait_done(cur, 5.0)
            else:
                t_from = cur.stop_wall if cur.stop_wall is not None else cur.sent_wall
                dt = cur.done_wall - t_from
                if cur.stop_wall is not None:
                    preempt_sim_max = max(preempt_sim_max, cur.done_sim - cur.stop_sim)
                if dt > wall_to_terminal_max:
                    wall_to_terminal_max, wall_to_terminal_max_gid = dt, cur.gid
                why = self.inconsistency(cur)
                if why:
                    inconsistent.append((cur, why))
                    print("[storm] INCONSISTENT: %s\n%s" % (why, cur.describe()))
            self.check_commands()
            if nxt is not None:
                # The preempting goal becomes the next sequence's goal, unless there is none.
                if seq + 1 < self.sequences:
                    rec = nxt
                else:
                    nxt.action = "cancel (end of storm)"
                    self.stop(nxt, "cancel")
                    nxt.gh.cancel()
                    if not self.wait_done(nxt, PREEMPT_SIM_S if not nxt.invalid else 1e9):
                        hangs.append(nxt)
                        print("[storm] HANG\n" + nxt.describe())
                    else:
                        why = self.inconsistency(nxt)
                        if why:
                            inconsistent.append((nxt, why))
        # A little quiet time for the last commands to arrive, then the end figures.
        time.sleep(2.0)
        self.check_commands(final=True)
        rss["at_end"] = self.node_rss_kb()
        rss["trend"] = rss_trend
        wall_total = time.time() - wall0

        states = collections.Counter()
        outcomes = collections.Counter()
        for g in self.goals:
            states[STATE_NAMES.get(g.state, str(g.state))] += 1
            key = OUTCOME_NAMES.get(g.result.outcome, "outcome %d" % g.result.outcome) \
                if g.result is not None else "no result"
            if g.result is not None and g.result.outcome == 0:
                key = "(none: %s)" % STATE_NAMES.get(g.state, g.state)
            outcomes[key] += 1
        fb = [(g.max_fb_force / g.force, g) for g in self.goals if not g.invalid and g.force > 0]
        fb_max = "none"
        if fb:
            ratio, g = max(fb, key=lambda x: x[0])
            fb_max = "%.3f (goal %d, %s, %.2f N, %s)" % (
                ratio, g.gid, "NAIVE" if g.goal.controller == GraspPrimitiveGoal.NAIVE else "ROBUST",
                g.force, g.max_fb_at)
        base = rss.get("after_warmup", rss["at_start_of_run"])
        growth = rss["at_end"] - base
        summary = collections.OrderedDict([
            ("sequences", self.sequences), ("goals", len(self.goals)),
            ("invalid_goals", sum(1 for g in self.goals if g.invalid)),
            ("resets", self.resets), ("actions", dict(actions)),
            ("phase_when_stopped", dict(collections.Counter(
                g.stop_phase for g in self.goals if g.stop_phase is not None))),
            ("terminal_states", dict(states)), ("outcomes", dict(outcomes)),
            ("hangs", len(hangs)), ("inconsistent", len(inconsistent)),
            ("lost", sum(1 for g in self.goals if g.gh is not None and
                         g.gh.get_comm_state() == CommState.LOST)),
            ("max_wall_s_to_terminal", round(wall_to_terminal_max, 3)),
            ("max_wall_s_to_terminal_goal", wall_to_terminal_max_gid),
            ("max_sim_s_stop_to_terminal", round(preempt_sim_max, 3)),
            ("hand_commands_checked", self.force_checks),
            ("hand_commands_hold_only", self.hold_only),
            ("hand_commands_without_source", self.no_source),
            ("hand_commands_wall_window_only", self.wall_only),
            ("hand_commands_several_sources", self.multi_source),
            ("max_commanded_torque_nm", self.max_torque),
            ("torque_bound_at_15N_nm", torque_bound(HAND_MAX_FORCE_N)),
            ("max_torque_over_bound", round(self.max_ratio, 4)),
            ("max_torque_over_bound_at", self.max_ratio_msg),
            ("force_violations", len(self.force_violations)),
            ("max_feedback_force_over_goal_force", fb_max),
            ("rss_kb", rss), ("rss_growth_kb", growth),
            ("wall_s", round(wall_total, 1)),
        ])
        text = json.dumps(summary, indent=1)
        print("[storm] summary\n" + text)
        sys.stdout.flush()
        if self.summary_path:
            with open(self.summary_path, "w") as f:
                f.write(text + "\n")
        for v in self.force_violations[:20]:
            print("[storm] FORCE: " + v)

        self.assertEqual(hangs, [], "%d goal(s) never ended:\n%s" %
                         (len(hangs), "\n".join(g.describe() for g in hangs[:10])))
        self.assertEqual(inconsistent, [], "%d inconsistent outcome(s):\n%s" % (
            len(inconsistent), "\n".join(w + "\n" + g.describe() for g, w in inconsistent[:10])))
        self.assertEqual(summary["lost"], 0, "goals LOST")
        self.assertEqual(self.force_violations, [],
                         "%d hand command(s) above the goal's torque bound, e.g.:\n%s" % (
                             len(self.force_violations), "\n".join(self.force_violations[:10])))
        self.assertTrue(growth < self.rss_limit_kb or growth < self.rss_limit_frac * base,
                        "grasp_primitive_node VmRSS grew %d kB (from %d kB)" % (growth, base))

    def inconsistency(self, g):
        """'' when the goal's end agrees with what was done to it, else why not."""
        st = g.state
        r = g.result
        oc = r.outcome if r is not None else None
        name = "%s/%s" % (STATE_NAMES.get(st, st), OUTCOME_NAMES.get(oc, oc))
        if st not in TERMINAL_STATES:
            return "not a terminal state: %s" % name
        if g.invalid:
            if st == GoalStatus.ABORTED and oc == GraspPrimitiveResult.INVALID_GOAL:
                return ""
            # A newer goal may come before the server looked at this one.
            if g.stop_wall is not None and st in (GoalStatus.RECALLED, GoalStatus.PREEMPTED):
                return ""
            return "invalid goal ended %s" % name
        if g.stop_wall is not None:
            if st == GoalStatus.PREEMPTED and oc == GraspPrimitiveResult.PREEMPTED:
                return ""
            if st == GoalStatus.RECALLED:
                return ""   # canceled / superseded before the server took it
            # Ended on its own before the cancel reached it: its end (sent + duration, both
            # lower bounds of the true times) must not be after the cancel's sim time.
            if r is not None and oc not in (0, GraspPrimitiveResult.PREEMPTED):
                if g.done_wall <= g.stop_wall:
                    return ""
                if g.sent_sim + r.duration <= g.stop_sim + CANCEL_RACE_SIM_S:
                    return ""
            return "after %s: %s (%s)" % (g.action, name, g.text)
        if oc == GraspPrimitiveResult.PREEMPTED or st in (GoalStatus.PREEMPTED, GoalStatus.RECALLED):
            return "preempted though nothing canceled or replaced it: %s (%s)" % (name, g.text)
        if oc == GraspPrimitiveResult.INVALID_GOAL:
            return "a valid goal refused: %s (%s)" % (name, g.text)
        return ""


if __name__ == "__main__":
    rostest.rosrun(PKG, "preemption_storm", Storm, sys.argv)
