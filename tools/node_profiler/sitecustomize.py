"""A sampling profiler for every Python process of a launch (issue 20 item 3: where the ROS path
spends its time at 1,000 plants; no py-spy on this machine).

    H3PROF_DIR=/tmp/prof PYTHONPATH=tools/node_profiler:$PYTHONPATH roslaunch farmbot_rosplan farm.launch ...

Every 5 ms (after H3PROF_DELAY seconds, default 20: sampling during the imports can deadlock on
their locks) it reads every thread's stack but its own, skips threads that wait (the leaf is a
wait, select, recv, sleep ...), and counts each function once per sample (inclusive) and the leaf;
every 10 s and at exit it writes PROGRAM-PID.txt in H3PROF_DIR with the top 60 and 40. Counts
are samples, not seconds: compare them within one process."""
import os
if os.environ.get("H3PROF_DIR"):
    import sys, threading, time, collections, atexit, heapq, os.path
    _WAIT = ("wait", "select", "poll", "sleep", "recv", "recv_into", "accept", "readline", "_wait_for_tstate_lock",
             "get", "acquire", "read", "epoll", "join", "serve_forever", "_recv_bytes", "spin")
    _leaf = collections.Counter()
    _incl = collections.Counter()
    _busy = [0]
    _name = os.path.basename(sys.argv[0] if sys.argv and sys.argv[0] else "python") + "-" + str(os.getpid())
    _me = None

    def _key(f):
        c = f.f_code
        return f"{os.path.basename(c.co_filename)}:{c.co_name}"

    def _dump():
        path = os.path.join(os.environ["H3PROF_DIR"], _name + ".txt")
        with open(path + ".tmp", "w") as out:
            out.write(f"busy samples {_busy[0]} (5 ms each) argv {sys.argv}\n-- inclusive --\n")
            for k, v in _incl.most_common(60):
                out.write(f"{v:7d} {k}\n")
            out.write("-- leaf --\n")
            for k, v in _leaf.most_common(40):
                out.write(f"{v:7d} {k}\n")
        os.replace(path + ".tmp", path)

    def _run():
        time.sleep(float(os.environ.get("H3PROF_DELAY", "20")))   # after the imports (their locks)
        last = time.monotonic()
        while True:
            time.sleep(0.005)
            for tid, frame in sys._current_frames().items():
                if tid == _me:
                    continue
                if frame.f_code.co_name in _WAIT:
                    continue
                _busy[0] += 1
                _leaf[_key(frame)] += 1
                seen = set()
                f = frame
                while f is not None:
                    k = _key(f)
                    if k not in seen:
                        seen.add(k); _incl[k] += 1
                    f = f.f_back
            if time.monotonic() - last > 10:
                last = time.monotonic()
                try: _dump()
                except Exception: pass

    t = threading.Thread(target=_run, daemon=True, name="h3prof")
    t.start()
    _me = t.ident
    atexit.register(lambda: _dump())
