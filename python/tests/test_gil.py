"""`track` releases the GIL: a second Python thread keeps running while a long `track`
call is in progress. The same probe around a call that holds the GIL
(`MobileManipulator._timed_forward`, a Rust loop that does not detach) sees the thread
stop, which shows that the probe can fail."""

from __future__ import annotations

import threading
import time

import baornn

PSO = {"solver": "pso", "swarm_size": 20, "max_iterations": 20}


def progress_during(call):
    """Runs `call()` on this thread while another thread spins a pure-Python loop and
    stamps the time every 200 iterations. Returns (stamps inside the middle 60 % of the call,
    the call's wall time). A thread can run Python code only while it holds the GIL, so if
    `call` held the GIL throughout, no stamp could fall in the middle of the call: the
    boundaries are excluded because the spinner may run just before the call takes the GIL
    (up to a switch interval, 5 ms) or just after it returns."""
    stamps = []
    stop = threading.Event()
    started = threading.Event()

    def spin():
        started.set()
        n = 0
        while not stop.is_set():
            n += 1
            if n % 200 == 0:
                stamps.append(time.perf_counter())

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    started.wait()
    t0 = time.perf_counter()
    call()
    t1 = time.perf_counter()
    stop.set()
    thread.join()
    lo, hi = t0 + 0.2 * (t1 - t0), t0 + 0.8 * (t1 - t0)
    return sum(lo <= s <= hi for s in stamps), t1 - t0


def _duration_for(seconds, robot, path):
    """A PSO run length that takes about `seconds` here (measured, so that the test is as
    long on a slow debug build as on a fast one)."""
    start = time.perf_counter()
    baornn.track(robot, path, duration=0.2, seed=0, **PSO)
    per_second = (time.perf_counter() - start) / 0.2
    return min(200.0, max(0.5, seconds / per_second))


def test_track_lets_other_threads_run(robot):
    path = baornn.paper_trajectories()["circle"]
    duration = _duration_for(1.0, robot, path)
    inside, wall = progress_during(
        lambda: baornn.track(robot, path, duration=duration, seed=1, **PSO))
    assert wall > 0.3, "the call was too short to tell"
    # Over the middle 0.6 s or more, a thread that gets any CPU at all stamps many times
    # (about 10^4 stamps per CPU second); 20 allows for a very busy machine.
    assert inside >= 20, (inside, wall)


def test_the_probe_sees_a_call_that_holds_the_gil(robot):
    state = robot.home()
    start = time.perf_counter()
    robot._timed_forward(state, 20_000)
    per_call = max((time.perf_counter() - start) / 20_000, 1e-8)
    n = int(min(2e8, max(1e5, 1.0 / per_call)))
    inside, wall = progress_during(lambda: robot._timed_forward(state, n))
    assert wall > 0.3, "the call was too short to tell"
    assert inside == 0, (inside, wall)
