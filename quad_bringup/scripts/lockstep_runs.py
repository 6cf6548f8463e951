"""Flying the whole pipeline from a script (repeat_seed, campaign): one `grasp_demo.launch` run in lockstep on a
master of its own, and what its bag says; or the same launch flown in one process without a master."""
import json
import os
import socket
import subprocess

import rosbag

# MissionResult fields that depend on the planner's wall clock, not on the flight.
WALL_CLOCK_FIELDS = {"planning_time", "replan_time_median", "replan_time_max", "message", "header"}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def fly(scenario, seed, directory, name, timeout, launch_args=()):
    """Runs grasp_demo.launch lockstep:=true real_time_factor:=0 on a free port; returns (bag, summary lines,
    status) with status 0 when the mission succeeded, its exit code otherwise, or "timeout"."""
    bag = os.path.join(directory, name + ".bag")
    log = os.path.join(directory, name + ".log")
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=directory)
    command = ["roslaunch", "-p", str(port), "quad_bringup", "grasp_demo.launch", "lockstep:=true",
               "real_time_factor:=0", "seed:=%d" % seed, "scenario:=" + scenario, "bag:=" + bag] + list(launch_args)
    with open(log, "w") as out:
        try:
            status = subprocess.run(command, stdout=out, stderr=subprocess.STDOUT, env=env, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            status = "timeout after %d s" % timeout
    with open(log) as f:
        summary = [line.strip() for line in f if line.startswith("grasp ")]
    return bag, summary, status, log


def results(bag):
    """The MissionResults recorded in `bag`, as dicts (empty when the bag is missing)."""
    if not os.path.exists(bag):
        return []
    out = []
    for _, m, _ in rosbag.Bag(bag).read_messages(topics=["/mission/result"]):
        out.append({f: getattr(m, f) for f in m.__slots__ if f != "header"})
    return out


def fly_in_process(scenario, seed, directory, name, timeout, launch_args=()):
    """Flies the same launch in one process without a master (fly_in_process, from the parameters
    `roslaunch --dump-params` gives for grasp_demo.launch with these arguments); returns (MissionResults as
    dicts, summary lines, status, log) with status 0 when the mission succeeded."""
    params = os.path.join(directory, name + ".params.yaml")
    log = os.path.join(directory, name + ".log")
    dump = ["roslaunch", "--dump-params", "quad_bringup", "grasp_demo.launch", "lockstep:=true", "real_time_factor:=0",
            "seed:=%d" % seed, "scenario:=" + scenario, "bag:=none"] + list(launch_args)
    with open(params, "w") as out, open(log, "w") as err:
        status = subprocess.run(dump, stdout=out, stderr=err).returncode
    if status != 0:
        return [], [], "roslaunch --dump-params exit %d" % status, log
    found, summary = [], []
    with open(log, "w") as out:
        try:
            run = subprocess.run(["rosrun", "quad_bringup", "fly_in_process", params], stdout=subprocess.PIPE,
                                 stderr=out, timeout=timeout, universal_newlines=True)
            status, text = run.returncode, run.stdout
        except subprocess.TimeoutExpired:
            status, text = "timeout after %d s" % timeout, ""
        out.write(text)
    for line in text.splitlines():
        if line.startswith("result "):
            found.append(json.loads(line[len("result "):]))
        elif line.startswith("grasp ") or line.startswith("fly_in_process:"):
            summary.append(line.strip())
    return found, summary, status, log
