#!/usr/bin/python3
"""The sharded jobs under mpirun (docs/SCALING.md), against one process.

On a small procedural dataset it made: `features` (HDF5 and TSV) and `render-dataset` with
`mpirun -np 2` give the same bytes as one process; a rank killed with SIGKILL in the middle of
`features` stops the job, and the job started again (with 2 ranks, or with 1) finishes with the
same bytes, nothing lost or duplicated; ranks given other settings stop before any work with a
message naming the rank and the setting; a rank that fails is named in the error.

  scripts/mpi_check.py --justask build/app/justask        # ctest `mpi_jobs`

The scaling figures: `justask bench ranks` (docs/SCALING.md).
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


def one_and_two_ranks(cmd, prefix):
    """An experiment run by one process and by 2 ranks (--runs PREFIX<name>, --out ....json):
    each one's results without wall-time fields, and the 2-rank run's process."""
    results = {}
    for name, ranks in (("one", 1), ("two", 2)):
        out = prefix + name
        c = cmd + ["--runs", out, "--out", out + ".json"]
        p = run(mpirun(2, *c) if ranks > 1 else c)
        with open(out + ".json") as f:
            results[name] = strip_seconds(json.load(f))
    return results, p


def records_in(log_path):
    try:
        return os.path.getsize(log_path)
    except OSError:
        return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--justask", required=True)
    a = ap.parse_args()
    if not shutil.which("mpirun"):
        fail("mpirun is missing (scripts/install-deps.sh installs openmpi-bin)")
    j = os.path.abspath(a.justask)
    work = tempfile.mkdtemp(prefix="justask_mpi_")
    t0 = time.time()
    try:
        ds = os.path.join(work, "ds")
        run([j, "dataset", "generate", "--out", ds, "--houses", "3", "--unseen", "2", "--paths", "6", "--seed", "5"])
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
        results, p = one_and_two_ranks(exp, os.path.join(work, "exp_"))
        if p.stdout.count("results:") != 1:
            fail("experiment asa: rank 0 alone should report:\n" + p.stdout)
        # One bar for the spread runs (rank 0's), none of the runs' own bars.
        bars = [l for l in p.stderr.splitlines() if "] " in l and "/s" in l]
        spread = [l for l in bars if l.startswith("experiment asa: 2 runs over 2 ranks [")]
        if not spread or spread[-1].split("] ")[1].split()[0] != "2/2" or any(l.startswith("train") for l in bars):
            fail("experiment asa: one progress bar of the runs expected on rank 0:\n" + p.stderr)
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

        # Fewer runs than ranks: the one run trained by both ranks together (data-parallel).
        out = os.path.join(work, "exp_dp")
        p = run(mpirun(2, *(exp[:exp.index("--ask-rewards") + 1] + ["0.2"] + exp[exp.index("--ask-rewards") + 2:] +
                            ["--runs", out, "--out", out + ".json"])))
        with open(out + ".json") as f:
            rows = json.load(f)["rows"]
        if "train asa (2 ranks)" not in p.stderr or not rows or \
                len(open(os.path.join(out, "asa_0.20", "log.csv")).read().splitlines()) != 4:
            fail("experiment asa: one run over 2 ranks should train data-parallel:\n%s\n%s" % (p.stderr, rows))
        log("experiment asa: one run over 2 ranks trained by both (data-parallel), %d result rows" % len(rows))

        # Human-guided exploration's fine-tuning runs spread over the ranks: the rows of one
        # process (the shipped agents on the dataset's unseen houses, a speaker of 2 iterations).
        assets = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets", "agents")
        pvocab = os.path.join(assets, "procedural_vocab.txt")
        unseen = os.path.join(ds, "tasks", "R2R_val_unseen.json")
        spk = os.path.join(work, "exp_speaker")
        run([j, "speaker", "train", "--graphs", os.path.join(ds, "connectivity"), "--vocab", pvocab, "--features",
             os.path.join(work, "one.h5"), "--train", unseen, "--out", spk, "--iterations", "2", "--hidden", "32",
             "--word-embedding", "16", "--quiet", "--threads", "1"])
        explore = [j, "experiment", "exploration", "--graphs", os.path.join(ds, "connectivity"), "--vocab", pvocab,
                   "--features", os.path.join(work, "one.h5"), "--tasks", unseen, "--base",
                   os.path.join(assets, "procedural_base.pt"), "--asa", os.path.join(assets, "procedural_asa.pt"),
                   "--speaker", os.path.join(spk, "best.pt"), "--sizes", "2,4", "--iterations", "2", "--threads", "1"]
        results, _ = one_and_two_ranks(explore, os.path.join(work, "explore_"))
        rows = {n: json.dumps(results[n]["rows"], sort_keys=True) for n in ("one", "two")}
        if rows["one"] != rows["two"] or len(results["one"]["rows"]) != 5:
            fail("experiment exploration: 2 ranks gave other rows than one process:\n%s\n%s" % (rows["one"],
                                                                                             rows["two"]))
        log("experiment exploration: 4 fine-tuning runs spread over 2 ranks = one process (5 rows)")

        # 7. The CNN: 2 ranks x 4 views = 1 process x 8 (batch norm over both ranks' rows), the
        # views rendered by both ranks; a 2-rank run killed after an epoch resumed by one process.
        cnn_one = cnn_train(j, ds, work, "one", 1)
        cnn_two = cnn_train(j, ds, work, "two", 2)
        worst = compare_cnn(cnn_one, cnn_two, "2 ranks")
        killed = os.path.join(work, "cnn_killed.onnx")
        cmd = mpirun(2, *cnn_command(j, ds, killed))
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        ckpt = killed[:-5] + ".checkpoint.pt"
        deadline = time.time() + 300
        while time.time() < deadline and proc.poll() is None and not os.path.exists(ckpt):
            time.sleep(0.02)
        pids = rank_pids(killed, 0) + rank_pids(killed, 1)
        if proc.poll() is not None or not pids:
            proc.communicate()
            fail("cnn train: the job ended before it could be killed")
        for pid in pids:
            os.kill(pid, signal.SIGKILL)
        proc.communicate(timeout=120)
        if os.path.exists(killed):
            fail("cnn train: a model was written although the job was killed")
        run(cnn_command(j, ds, killed) + ["--resume"])
        worst = max(worst, compare_cnn(cnn_one, killed, "killed with 2 ranks, resumed by 1"))
        log("cnn train: 2 ranks x batch 4 = 1 process x batch 8, and killed with 2 ranks after an epoch and resumed "
            "by 1 (worst relative difference of the epochs' losses %.1e, tolerance 1e-4)" % worst)

        # The scaling bench runs (its figures: docs/SCALING.md), small.
        bj = os.path.join(work, "bench.json")
        run([j, "bench", "ranks", "--dataset", ds, "--width", "48", "--height", "36", "--batch", "8", "--hidden", "32",
             "--iterations", "3", "--json", bj])
        figures = {f["name"]: f for f in json.load(open(bj))["figures"]}
        for name in ("features 1 rank(s)", "features 2 rank(s)", "agent train 1 rank(s)", "agent train 2 rank(s)"):
            if name not in figures or not figures[name]["value"] > 0:
                fail("bench ranks: no figure '%s' in %s" % (name, sorted(figures)))
        if "same bytes as one process" not in figures["features 2 rank(s)"]["note"]:
            fail("bench ranks: the 2-rank store should have one process's bytes: " + str(figures["features 2 rank(s)"]))
        log("bench ranks: runs (features %.1f / %.1f viewpoints/s, training %.3f / %.3f s/iteration at 1 / 2 ranks)"
            % (figures["features 1 rank(s)"]["value"], figures["features 2 rank(s)"]["value"],
               figures["agent train 1 rank(s)"]["value"], figures["agent train 2 rank(s)"]["value"]))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    log("mpi_check: ok in %.0f s" % (time.time() - t0))


def cnn_command(j, ds, out):
    return [j, "cnn", "train", "--dataset", ds, "--out", out, "--views", "8", "--epochs", "4", "--batch", "8",
            "--max-viewpoints", "8", "--crop", "160", "--threads", "1", "--seed", "3", "--lr", "0.0005"]


def cnn_train(j, ds, work, name, ranks):
    out = os.path.join(work, "cnn_%s.onnx" % name)
    cmd = cnn_command(j, ds, out)
    p = run(mpirun(ranks, *cmd) if ranks > 1 else cmd)
    if p.stdout.count("default CNN:") != 1:
        fail("cnn train: rank 0 alone should report:\n" + p.stdout)
    return out


def compare_cnn(a, b, what):
    """The worst relative difference of two trained CNNs' loss curves (each epoch's mean loss;
    float summation order only: fails above 1e-4); their unseen scores within 0.02 and their
    weights within 1% of each tensor's largest (Adam's first steps turn gradients near zero,
    which the summation order flips in sign, into steps of the learning rate)."""
    import numpy
    import onnx
    from onnx import numpy_helper
    ja, jb = (json.load(open(x[:-5] + ".json")) for x in (a, b))
    la, lb = ja["training"]["epoch_mean_losses"], jb["training"]["epoch_mean_losses"]
    if len(la) != len(lb) or not la:
        fail("cnn train (%s): %d epoch losses against one process's %d" % (what, len(lb), len(la)))
    worst = 0.0
    for k, (x, y) in enumerate(zip(la, lb)):
        worst = max(worst, abs(x - y) / abs(x))
        if abs(x - y) > 1e-4 * abs(x):
            fail("cnn train (%s): epoch %d loss %.9g against one process's %.9g" % (what, k + 1, y, x))
    for k in ("room_top1", "objects_micro_f1"):
        if abs(ja["accuracy_unseen"][k] - jb["accuracy_unseen"][k]) > 0.02:
            fail("cnn train (%s): unseen %s %.4f against one process's %.4f"
                 % (what, k, jb["accuracy_unseen"][k], ja["accuracy_unseen"][k]))
    wa = {t.name: numpy_helper.to_array(t) for t in onnx.load(a).graph.initializer}
    wb = {t.name: numpy_helper.to_array(t) for t in onnx.load(b).graph.initializer}
    if sorted(wa) != sorted(wb):
        fail("cnn train (%s): other tensors than one process's" % what)
    for name, x in wa.items():
        if x.dtype.kind != "f":
            continue
        d = float(numpy.abs(x - wb[name]).max()) / max(float(numpy.abs(x).max()), 1e-12)
        if d > 1e-2:
            fail("cnn train (%s): weights %s differ by %.2e of their largest value" % (what, name, d))
    return worst


if __name__ == "__main__":
    main()
