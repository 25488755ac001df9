#!/usr/bin/python3
"""The sharded jobs under mpirun (docs/SCALING.md), against one process.

On a small procedural dataset it made: `features` (HDF5 and TSV) and `render-dataset` with
`mpirun -np 2` give the same bytes as one process; a rank killed with SIGKILL in the middle of
`features` stops the job, and the job started again (with 2 ranks, or with 1) finishes with the
same bytes, nothing lost or duplicated; ranks given other settings stop before any work with a
message naming the rank and the setting; a rank that fails is named in the error.

  scripts/mpi_check.py --justask build/app/justask        # ctest `mpi_jobs`
  scripts/mpi_check.py --justask build/app/justask --bench  # + the scaling figures (1 and 2 ranks)
"""

import argparse
import filecmp
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time


def log(msg):
    print(msg, flush=True)


def fail(msg):
    print("mpi_check: FAILED: " + msg, flush=True)
    sys.exit(1)


def mpirun(ranks, *args, env=None):
    """The mpirun command line for `ranks` copies of args (or the MPMD form for a list of args)."""
    cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "none"]
    if isinstance(ranks, int):
        return cmd + ["-np", str(ranks)] + list(args)
    for i, a in enumerate(ranks):
        if i:
            cmd.append(":")
        cmd += ["-np", "1"] + list(a)
    return cmd


def run(cmd, expect=0, timeout=600):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if expect is not None and p.returncode != expect:
        fail("%s: exit %d (expected %d)\n%s%s" % (" ".join(cmd), p.returncode, expect, p.stdout, p.stderr))
    return p


def same_tree(a, b):
    """Whether two folders hold the same files with the same bytes."""
    cmp = filecmp.dircmp(a, b)
    if cmp.left_only or cmp.right_only or cmp.diff_files or cmp.funny_files:
        return False
    _, mismatch, errors = filecmp.cmpfiles(a, b, cmp.common_files, shallow=False)
    if mismatch or errors:
        return False
    return all(same_tree(os.path.join(a, d), os.path.join(b, d)) for d in cmp.common_dirs)


def rank_pids(marker, rank):
    """Processes of rank `rank` whose command line holds `marker`."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                cmdline = f.read().decode(errors="replace")
            with open("/proc/%s/environ" % pid, "rb") as f:
                env = f.read().decode(errors="replace").split("\0")
        except OSError:
            continue
        if marker in cmdline and "mpirun" not in cmdline and "OMPI_COMM_WORLD_RANK=%d" % rank in env:
            found.append(int(pid))
    return found


def justask_line(text):
    """The first `justask:` line of a job's stderr (mpirun adds its own banner)."""
    return next((l for l in text.splitlines() if l.startswith("justask:")), text.strip()[:200])


def strip_seconds(v):
    """A JSON value without its wall-time fields."""
    if isinstance(v, dict):
        return {k: strip_seconds(x) for k, x in v.items() if "seconds" not in k and k not in ("command", "agents")}
    if isinstance(v, list):
        return [strip_seconds(x) for x in v]
    return v


def same_csv_but_seconds(a, b):
    """Two training log.csv files equal except their seconds column."""
    with open(a) as fa, open(b) as fb:
        ra, rb = [l.rstrip("\n").split(",") for l in fa], [l.rstrip("\n").split(",") for l in fb]
    if len(ra) != len(rb) or not ra:
        return False
    col = ra[0].index("seconds")
    return all(x[:col] + x[col + 1:] == y[:col] + y[col + 1:] for x, y in zip(ra, rb))


def records_in(log_path):
    try:
        return os.path.getsize(log_path)
    except OSError:
        return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--justask", required=True)
    ap.add_argument("--bench", action="store_true", help="also time 1 and 2 ranks on a larger dataset")
    a = ap.parse_args()
    if not shutil.which("mpirun"):
        fail("mpirun is missing (scripts/install-deps.sh installs openmpi-bin)")
    j = os.path.abspath(a.justask)
    work = tempfile.mkdtemp(prefix="justask_mpi_")
    t0 = time.time()
    try:
        ds = os.path.join(work, "ds")
        run([j, "dataset", "generate", "--out", ds, "--houses", "3", "--unseen", "2", "--paths", "2", "--seed", "5"])
        view = ["--width", "48", "--height", "36"]

        # 1. Same bytes as one process.
        for ext in ("h5", "tsv"):
            one, two = os.path.join(work, "one." + ext), os.path.join(work, "two." + ext)
            run([j, "features", "--dataset", ds, "--out", one, "--threads", "1"] + view)
            p = run(mpirun(2, j, "features", "--dataset", ds, "--out", two, "--threads", "1", *view))
            if not filecmp.cmp(one, two, shallow=False):
                fail("features .%s: 2 ranks gave other bytes than one process" % ext)
            if "by 2 ranks" not in p.stdout or p.stdout.count("viewpoints x 36") != 1:
                fail("features: rank 0 alone should report the whole job:\n" + p.stdout)
            log("features .%s: 2 ranks = 1 process (bytes)" % ext)
        r1, r2 = os.path.join(work, "r1"), os.path.join(work, "r2")
        run([j, "render-dataset", "--dataset", ds, "--out", r1, "--depth"] + view)
        run(mpirun(2, j, "render-dataset", "--dataset", ds, "--out", r2, "--depth", *view))
        if not same_tree(r1, r2):
            fail("render-dataset: 2 ranks gave other files than one process")
        log("render-dataset: 2 ranks = 1 process (every file)")

        # 2. A rank killed mid-run; the job started again with 2 ranks, then killed again and
        # finished by one process.
        one = os.path.join(work, "one.h5")
        for resume_ranks in (2, 1):
            out = os.path.join(work, "killed%d.h5" % resume_ranks)
            cmd = mpirun(2, j, "features", "--dataset", ds, "--out", out, "--threads", "1", *view)
            for attempt in range(2):
                log1 = out + ".worklog.1"
                start = records_in(log1)
                proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                deadline = time.time() + 120
                # Kill rank 1 once its work log has grown by two records (37 KB each) this run.
                pids = []
                while time.time() < deadline and proc.poll() is None:
                    pids = rank_pids(out, 1)
                    if pids and records_in(log1) > start + 75000:
                        break
                    time.sleep(0.05)
                if proc.poll() is not None or not pids:
                    proc.communicate()
                    fail("features: the job ended before rank 1 could be killed (attempt %d)" % attempt)
                for pid in pids:
                    os.kill(pid, signal.SIGKILL)
                proc.communicate(timeout=120)
                if proc.returncode == 0:
                    fail("features: the job reported success with rank 1 killed")
                if os.path.exists(out):
                    fail("features: a store was written although rank 1 was killed")
                if attempt == 0 and resume_ranks == 1:
                    break
            if resume_ranks == 2:
                run(cmd)
            else:
                run([j, "features", "--dataset", ds, "--out", out, "--threads", "1"] + view)
            if not filecmp.cmp(one, out, shallow=False):
                fail("features: killed and resumed with %d rank(s): other bytes than one process" % resume_ranks)
            leftovers = [f for f in os.listdir(work) if f.startswith(os.path.basename(out) + ".worklog")]
            if leftovers:
                fail("features: work logs left after the resumed job: %s" % leftovers)
            log("features: rank 1 killed, resumed with %d rank(s): same bytes, no log left" % resume_ranks)

        # 3. Ranks that disagree stop before any work, naming the rank and the setting.
        out = os.path.join(work, "disagree.h5")
        base = [j, "features", "--dataset", ds, "--out", out, "--threads", "1", "--height", "36"]
        p = run(mpirun([base + ["--width", "48"], base + ["--width", "40"]]), expect=None)
        if p.returncode == 0 or "rank 1 disagrees with rank 0" not in p.stderr or "40x36" not in p.stderr:
            fail("features: disagreeing ranks: exit %d\n%s" % (p.returncode, p.stderr))
        if p.stderr.count("disagrees") != 1:
            fail("features: the disagreement should be printed once:\n" + p.stderr)
        if any(f.startswith("disagree.h5") for f in os.listdir(work)):
            fail("features: disagreeing ranks wrote files")
        log("features: disagreeing ranks stopped before any work: %s" % justask_line(p.stderr))

        # 4. A rank that fails is named: the last viewpoint's first view is a folder, so the
        # rank rendering it (the last slice) fails to write it.
        r3 = os.path.join(work, "r3")
        shutil.copytree(r1, r3)
        scan = sorted(os.listdir(r3))[-1]
        last = sorted(f for f in os.listdir(os.path.join(r3, scan)) if f.endswith("_0.png"))[-1]
        for f in os.listdir(os.path.join(r3, scan)):
            if f.startswith(last[:-len("_0.png")]):
                os.remove(os.path.join(r3, scan, f))
        os.makedirs(os.path.join(r3, scan, last))
        p = run(mpirun(2, j, "render-dataset", "--dataset", ds, "--out", r3, "--depth", *view), expect=None)
        if p.returncode != 1 or "render-dataset: rank 1 failed" not in p.stderr or last not in p.stderr:
            fail("render-dataset: a failing rank: exit %d\n%s" % (p.returncode, p.stderr))
        log("render-dataset: the failing rank named: %s" % justask_line(p.stderr)[:200])

        # 5. Data-parallel training: 2 ranks with 4 rows each train as one process with 8 (the
        # same imitation loss at every iteration up to float summation order); resumed with
        # another rank count; disagreeing ranks and a batch that does not split stopped.
        vocab = os.path.join(work, "vocab.txt")
        run([j, "vocab", "--tasks", os.path.join(ds, "tasks", "R2R_train.json"), "--min-count", "1", "--out", vocab])
        cfg = os.path.join(work, "train.json")
        with open(cfg, "w") as f:  # no dropout, no sampling: the runs are deterministic
            f.write('{"model": {"dropout": 0, "feature_dropout": 0}, "reinforce": false}\n')
        base = [j, "agent", "train", "--graphs", os.path.join(ds, "connectivity"), "--vocab", vocab, "--features",
                os.path.join(work, "one.h5"), "--train", os.path.join(ds, "tasks", "R2R_train.json"), "--threads", "1",
                "--hidden", "32", "--quiet", "--config", cfg]
        val = ["--val", os.path.join(ds, "tasks", "R2R_val_seen.json"), "--eval-every", "4", "--eval-episodes", "8"]
        train = base + ["--batch", "8"] + val
        runs = {}
        for name, cmd in (("one", train + ["--iterations", "12"]),
                          ("two", mpirun(2, *(train + ["--iterations", "12"]))),
                          ("resumed", mpirun(2, *(train + ["--iterations", "6"])))):
            out = os.path.join(work, "train_" + name)
            run(cmd + ["--out", out])
            runs[name] = out
        run(train + ["--iterations", "12", "--resume", "--out", runs["resumed"]])  # 6 more by one process
        curves = {}
        for name, out in runs.items():
            with open(os.path.join(out, "log.jsonl")) as f:
                curves[name] = [json.loads(line)["ml_loss"] for line in f]
        worst = 0.0
        for name in ("two", "resumed"):
            if len(curves[name]) != 12:
                fail("agent train (%s): %d log lines, expected 12" % (name, len(curves[name])))
            for k, (x, y) in enumerate(zip(curves["one"], curves[name])):
                rel = abs(x - y) / max(abs(x), 1e-12)
                worst = max(worst, rel)
                if rel > 1e-4:
                    fail("agent train (%s): iteration %d loss %.9g against one process's %.9g" % (name, k + 1, y, x))
        # Validation shared by the ranks: the same navigation error as one process's (the greedy
        # argmax of weights equal to float precision; 1 mm of slack).
        vals = {}
        for name in ("one", "two"):
            with open(os.path.join(runs[name], "log.jsonl")) as f:
                vals[name] = [(l["iteration"], round(l["val_ne"], 4)) for l in map(json.loads, f) if "val_ne" in l]
        if [i for i, _ in vals["one"]] != [4, 8, 12] or [i for i, _ in vals["two"]] != [4, 8, 12]:
            fail("agent train: validation at %s / %s, expected iterations 4, 8, 12" % (vals["one"], vals["two"]))
        if any(abs(a[1] - b[1]) > 1e-3 for a, b in zip(vals["one"], vals["two"])):
            fail("agent train: validation over 2 ranks %s against one process's %s" % (vals["two"], vals["one"]))
        log("agent train: validation over 2 ranks NE %s m, one process %s m"
            % ([v for _, v in vals["two"]], [v for _, v in vals["one"]]))
        log("agent train: 2 ranks x batch 4 = 1 process x batch 8 over 12 iterations, and 6 + 6 resumed with "
            "1 rank (worst relative loss difference %.1e, tolerance 1e-4)" % worst)
        if not os.path.exists(os.path.join(runs["two"], "best.pt")):
            fail("agent train: rank 0 wrote no best.pt")
        p = run(mpirun([train + ["--iterations", "2", "--out", os.path.join(work, "tx")],
                        base + ["--batch", "4", "--iterations", "2", "--out", os.path.join(work, "tx")]]),
                expect=None)
        if p.returncode == 0 or "agent train: rank 1 disagrees with rank 0" not in p.stderr:
            fail("agent train: disagreeing ranks: exit %d\n%s" % (p.returncode, p.stderr))
        p = run(mpirun(2, *(base + ["--batch", "7", "--iterations", "2", "--out", os.path.join(work, "ty")])),
                expect=None)
        if p.returncode == 0 or "multiple of the ranks" not in p.stderr:
            fail("agent train: a batch of 7 over 2 ranks: exit %d\n%s" % (p.returncode, p.stderr))
        log("agent train: disagreeing ranks and a batch of 7 over 2 ranks stopped: %s" % justask_line(p.stderr))

        # The speaker: 2 ranks x 4 paths = 1 process x 8 (dropout off), the loss per word of the
        # whole batch at every iteration.
        speaker = [j, "speaker", "train", "--graphs", os.path.join(ds, "connectivity"), "--vocab", vocab, "--features",
                   os.path.join(work, "one.h5"), "--train", os.path.join(ds, "tasks", "R2R_train.json"), "--threads",
                   "1", "--batch", "8", "--iterations", "10", "--hidden", "32", "--word-embedding", "16", "--quiet",
                   "--dropout", "0"]
        losses = {}
        for name, ranks in (("one", 1), ("two", 2)):
            out = os.path.join(work, "speaker_" + name)
            run((mpirun(2, *speaker) if ranks > 1 else speaker) + ["--out", out])
            with open(os.path.join(out, "log.csv")) as f:
                losses[name] = [float(line.split(",")[1]) for line in list(f)[1:]]
        if len(losses["two"]) != 10 or any(abs(x - y) > 1e-4 * abs(x) for x, y in zip(losses["one"], losses["two"])):
            fail("speaker train: 2 ranks %s against one process's %s" % (losses["two"], losses["one"]))
        log("speaker train: 2 ranks x batch 4 = 1 process x batch 8 over 10 iterations (loss per word within 1e-4)")

        # 6. Many runs: `experiment asa` with two ask rewards, one run per rank, against one
        # process: the same results (wall-time fields aside) and the same agents.
        exp = [j, "experiment", "asa", "--graphs", os.path.join(ds, "connectivity"), "--vocab", vocab, "--features",
               os.path.join(work, "one.h5"), "--tasks", os.path.join(ds, "tasks", "R2R_val_seen.json"),
               "--ask-rewards", "0.1,0.3", "--base", os.path.join(runs["one"], "last.pt"), "--train-tasks",
               os.path.join(ds, "tasks", "R2R_train.json"), "--iterations", "3"]
        results = {}
        for name, ranks in (("one", 1), ("two", 2)):
            out = os.path.join(work, "exp_" + name)
            cmd = exp + ["--runs", out, "--out", out + ".json"]
            p = run(mpirun(2, *cmd) if ranks > 1 else cmd)
            with open(out + ".json") as f:
                results[name] = strip_seconds(json.load(f))
            if ranks > 1 and p.stdout.count("results:") != 1:
                fail("experiment asa: rank 0 alone should report:\n" + p.stdout)
        if json.dumps(results["one"]["rows"], sort_keys=True) != json.dumps(results["two"]["rows"], sort_keys=True):
            fail("experiment asa: 2 ranks gave other rows than one process:\n%s\n%s" % (results["one"]["rows"],
                                                                                    results["two"]["rows"]))
        for r in ("asa_0.10", "asa_0.30"):
            if not filecmp.cmp(os.path.join(work, "exp_one", r, "log.csv"), os.path.join(work, "exp_two", r, "log.csv"),
                               shallow=False) and not same_csv_but_seconds(os.path.join(work, "exp_one", r, "log.csv"),
                                                                           os.path.join(work, "exp_two", r, "log.csv")):
                fail("experiment asa: run %s trained differently on its rank" % r)
        if len(results["one"]["rows"]) < 2:
            fail("experiment asa: %d result rows, expected one per agent at least" % len(results["one"]["rows"]))
        log("experiment asa: 2 runs spread over 2 ranks = one process (%d result rows, training logs)"
            % len(results["one"]["rows"]))
        out = os.path.join(work, "exp_x")
        p = run(mpirun([exp + ["--runs", out, "--out", out + ".json"],
                        exp[:-1] + ["4", "--runs", out, "--out", out + ".json"]]), expect=None)
        if p.returncode == 0 or "experiment asa: rank 1 disagrees with rank 0" not in p.stderr or os.path.exists(out):
            fail("experiment asa: disagreeing ranks: exit %d\n%s" % (p.returncode, p.stderr))
        log("experiment asa: disagreeing ranks stopped before training: %s" % justask_line(p.stderr))

        if a.bench:
            bench(j, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    log("mpi_check: ok in %.0f s" % (time.time() - t0))


def bench(j, work):
    """Viewpoints/s of features and render-dataset with 1 and 2 ranks (a bigger dataset)."""
    ds = os.path.join(work, "bench_ds")
    run([j, "dataset", "generate", "--out", ds, "--houses", "6", "--unseen", "2", "--paths", "2", "--seed", "9"])
    for name, args in (("features", ["features", "--dataset", ds, "--threads", "1"]),
                       ("render-dataset", ["render-dataset", "--dataset", ds])):
        for ranks in (1, 2):
            out = os.path.join(work, "bench_%s_%d" % (name, ranks)) + (".h5" if name == "features" else "")
            cmd = [j] + args + ["--out", out]
            if ranks > 1:
                cmd = mpirun(ranks, *cmd)
            t = time.time()
            p = run(cmd)
            secs = time.time() - t
            n = int(p.stdout.split(" viewpoints")[0].split()[-1])
            log("bench %-15s %d rank(s): %4d viewpoints in %6.1f s = %6.1f viewpoints/s (mpirun start included)"
                % (name, ranks, n, secs, n / secs))
    # Training: batch 32 of EnvDrop's 512 hidden on the features above; one rank with 2 threads
    # against 2 ranks with one each (median seconds per iteration after 5 warm-up iterations).
    vocab = os.path.join(work, "bench_vocab.txt")
    run([j, "vocab", "--tasks", os.path.join(ds, "tasks", "R2R_train.json"), "--min-count", "1", "--out", vocab])
    train = ["agent", "train", "--graphs", os.path.join(ds, "connectivity"), "--vocab", vocab, "--features",
             os.path.join(work, "bench_features_1.h5"), "--train", os.path.join(ds, "tasks", "R2R_train.json"),
             "--batch", "32", "--iterations", "25", "--quiet"]
    for ranks in (1, 2):
        out = os.path.join(work, "bench_train_%d" % ranks)
        cmd = [j] + train + ["--threads", str(2 // ranks), "--out", out]
        run(mpirun(ranks, *cmd) if ranks > 1 else cmd)
        with open(os.path.join(out, "log.jsonl")) as f:
            t = [json.loads(line)["seconds"] for line in f]
        steps = sorted(b - a for a, b in zip(t[5:], t[6:]))
        log("bench agent train     %d rank(s): batch 32, median %.3f s/iteration (%d thread(s) per rank)"
            % (ranks, steps[len(steps) // 2], 2 // ranks))


if __name__ == "__main__":
    main()
