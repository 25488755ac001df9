#!/usr/bin/python3
"""Crash-consistency tests of justask's resumable jobs (docs/RELIABILITY.md, "Crash consistency").

Kill schedule: each job runs once uninterrupted (a small config), then again with SIGKILL sent at
--kills moments drawn uniformly over the uninterrupted run's wall time (seeded; the seed is
printed), resumed after every kill. Whenever the killed run finishes before its kills are used
up, its output is compared and a fresh killed run starts, so every kill lands somewhere in a
whole job. The finished outputs must equal the uninterrupted run's: the same bytes (documented
wall-time fields aside) for the deterministic jobs; for the server, the same set of interaction
records, none duplicated or torn.

Full disk (--full-disk): the main writers run under a file-size limit (RLIMIT_FSIZE, SIGXFSZ
ignored, so writes fail with EFBIG). Each must stop with exit status 1 and
`justask: error: <file>: ...` naming a file of its output, leave no output that a later run
takes as complete, and finish with the same bytes once the limit is lifted.

  scripts/kill_schedule.py --justask build/app/justask --kills 20 --seed 1   # the documented run
  scripts/kill_schedule.py --justask build/app/justask --kills 3 --full-disk  # make test's
"""

import argparse
import http.client
import json
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOKEN = "killschedule0123456789abcdef"


def log(msg):
    print(msg, flush=True)


# ---------------------------------------------------------------------------------------------
# Comparing outputs


def seconds_free_json(text):
    """A JSON document with its documented wall-time fields removed."""
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items()
                    if k not in ("seconds", "render_seconds", "train_seconds")}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v
    return json.dumps(strip(json.loads(text)), sort_keys=True)


def normalized(rel, data):
    """What is compared of one output file: its bytes, but for the wall-time fields."""
    name = os.path.basename(rel)
    if name == "log.jsonl":
        return "\n".join(seconds_free_json(l) for l in data.decode().splitlines()).encode()
    if name == "log.csv":
        lines = data.decode().splitlines()
        if not lines:
            return b""
        col = lines[0].split(",").index("seconds")
        return "\n".join(",".join(c for i, c in enumerate(l.split(",")) if i != col) for l in lines).encode()
    if rel.endswith(".json") and name not in ("config.json",):
        try:
            return seconds_free_json(data.decode()).encode()
        except ValueError:
            return data
    return data


# Files that hold wall time themselves (a checkpoint's state records the seconds trained) or
# only exist while a job runs.
IGNORED = re.compile(r"(^|/)checkpoint\.pt$|\.checkpoint\.pt$")


def run_dir(work, job, k):
    """The output folder of run k of a job (0: the uninterrupted one). All of one length, so
    that files which record their own path (a command line in a results file or an ONNX doc
    string) differ only in those bytes, which tree() masks."""
    return os.path.join(work, f"{job.name}_run{k:02d}")


def tree(path, root):
    """{relative path: normalized content} of every file under `path` (or of the file), with
    the run folder `root` written as <RUN>."""
    out = {}
    mask = root.rstrip("/").encode()

    def read(full):
        with open(full, "rb") as f:
            return f.read().replace(mask, b"<RUN>"[:len(mask)].ljust(len(mask), b"_"))
    if os.path.isfile(path):
        out[os.path.basename(path)] = normalized(os.path.basename(path), read(path))
        return out
    for d, _, files in os.walk(path):
        for n in files:
            full = os.path.join(d, n)
            rel = os.path.relpath(full, path)
            if IGNORED.search(rel):
                continue
            out[rel] = normalized(rel, read(full))
    return out


def differences(a, b):
    diff = sorted(set(a) ^ set(b))
    diff += sorted(k for k in set(a) & set(b) if a[k] != b[k])
    return diff


# ---------------------------------------------------------------------------------------------
# The jobs


class Job:
    """A resumable command: start(out) runs it into `out` (resuming what is there)."""
    name = ""
    deterministic = True
    stdout_to_file = False

    def __init__(self, env):
        self.env = env

    def command(self, out, resume):
        raise NotImplementedError

    def compared(self, out):
        return out

    def resumable(self, out):
        return True  # whether `command(out, True)` may be run (a checkpoint exists...)

    def start(self, out, limit=None):
        resume = self.resumable(out)
        cmd = self.command(out, resume)
        errf = open(out.rstrip("/") + ".stderr", "ab")
        stdout = errf if self.stdout_to_file else subprocess.DEVNULL

        def pre():
            os.setsid()
            if limit is not None:
                signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
                resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))
        p = subprocess.Popen(cmd, stdout=stdout, stderr=errf, preexec_fn=pre,
                             env=dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1"))
        errf.close()
        return p


class BinaryJob(Job):
    """`justask ARGS --out OUT` (and `--resume` where the job needs it to go on)."""
    def __init__(self, env, args, resume_flag=None):
        super().__init__(env)
        self.args = args
        self.resume_flag = resume_flag

    def command(self, out, resume):
        cmd = [self.env.justask] + self.args + ["--out", self.target(out)]
        if resume and self.resume_flag:
            cmd.append(self.resume_flag)
        return cmd

    def target(self, out):
        return out


class FileOutJob(BinaryJob):
    """A job whose --out is a file inside the output folder."""
    def __init__(self, env, args, filename):
        super().__init__(env, args)
        self.filename = filename

    def target(self, out):
        os.makedirs(out, exist_ok=True)
        return os.path.join(out, self.filename)


class CheckpointJob(BinaryJob):
    """Training: `--resume` once a checkpoint is there (a kill before the first one restarts)."""
    def __init__(self, env, args, checkpoint):
        super().__init__(env, args, resume_flag="--resume")
        self.checkpoint = checkpoint

    def resumable(self, out):
        return os.path.exists(os.path.join(out, self.checkpoint))


class CnnJob(CheckpointJob):
    def target(self, out):
        os.makedirs(out, exist_ok=True)
        return os.path.join(out, "cnn.onnx")


class ServeJob(Job):
    """The web app: sessions answered over HTTP while the server is killed and restarted."""
    name = "serve"
    deterministic = False
    stdout_to_file = True  # the URL (and so the port) is printed there

    def __init__(self, env, episodes):
        super().__init__(env)
        self.episodes = episodes

    def command(self, out, resume):
        e = self.env
        return [e.justask, "serve", "--dataset", e.data, "--agent", e.asa, "--base-agent", e.agent,
                "--vocab", e.vocab, "--tasks", e.serve_tasks, "--state", out, "--port", "0", "--token", TOKEN,
                "--view-width", "64", "--view-height", "48"]

    def compared(self, out):
        return os.path.join(out, "interactions.jsonl")


# ---------------------------------------------------------------------------------------------
# Running a job: uninterrupted, under the kill schedule, under a file-size limit


def wait(p, timeout):
    try:
        return p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        return None


def kill(p):
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    p.wait()


def run_to_end(job, out, limit=None, timeout=600):
    p = job.start(out, limit)
    rc = wait(p, timeout)
    if rc is None:
        kill(p)
        raise RuntimeError(f"{job.name}: no end after {timeout} s")
    return rc


class Counts:
    def __init__(self):
        self.kills = self.resumes = self.finished = self.equal = 0
        self.torn = self.dupes = 0


def killed_runs(job, work, reference, kills, rng, full_seconds):
    """Kills at `kills` moments uniform over (0, full_seconds); returns Counts. A run that ends
    before its kill is compared, and the next kill goes to a fresh run."""
    c = Counts()
    attempt = 0
    out = None
    while c.kills < kills or out is not None:
        if out is None:
            attempt += 1
            out = run_dir(work, job, attempt)
            shutil.rmtree(out, ignore_errors=True)
        else:
            c.resumes += 1  # this start goes on from a killed run's files
        at = rng.uniform(0, full_seconds) if c.kills < kills else None  # None: to the end
        if hasattr(job, "drive"):
            rc = job.drive(out, at)
        else:
            p = job.start(out)
            rc = wait(p, at if at is not None else 600)
            if rc is None:
                kill(p)
                if at is None:
                    raise RuntimeError(f"{job.name}: no end after 600 s in {out}")
        if rc is None:
            c.kills += 1
            continue
        if rc != 0:
            raise RuntimeError(f"{job.name}: exit status {rc} in {out} (see {out}.stderr)")
        c.finished += 1
        if compare(job, reference, out, c):
            c.equal += 1
        out = None
    return c


def compare(job, reference, out, c):
    if not job.deterministic:
        return job.same_items(job.compared(reference), job.compared(out), c)
    diff = differences(tree(job.compared(reference), reference), tree(job.compared(out), out))
    if diff:
        log(f"  {job.name}: {out} differs from {reference}: {diff[:5]}")
    return not diff


# ---------------------------------------------------------------------------------------------
# The server's driver


def request(port, method, path, body=None, timeout=30):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=data, method=method,
                                 headers={"Authorization": "Bearer " + TOKEN, "Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"null")


def serve_port(errpath, offset, p, timeout=120):
    """The port this server prints (after `offset` bytes of its log: earlier runs' lines)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        if p.poll() is not None:
            return None
        try:
            with open(errpath, "rb") as f:
                f.seek(offset)
                text = f.read().decode(errors="replace")
        except FileNotFoundError:
            text = ""
        ports = re.findall(r"http://127\.0\.0\.1:(\d+)/", text)
        if ports:
            return int(ports[-1])
        time.sleep(0.05)
    return None


class ServerGone(Exception):
    pass


def drive_sessions(port, episodes):
    """Runs one session per episode to its end, answering every question with candidate 1."""
    st, eps = request(port, "GET", "/api/episodes")
    wanted = [e["id"] for e in eps["episodes"]][:episodes]
    while True:
        st, lst = request(port, "GET", "/api/sessions")
        have = {s["episode"]: s["id"] for s in lst["sessions"]}
        todo = [e for e in wanted if e not in have]
        if not todo:
            break
        request(port, "POST", "/api/sessions", {"episode": todo[0], "policy": "asa"})
    for ep in wanted:
        sid = have[ep]
        for _ in range(100):
            st, s = request(port, "GET", f"/api/sessions/{sid}")
            if s["status"] == "finished":
                break
            if s["status"] == "asking":
                q = s["question"]
                label = q["candidates"][0]["label"] if q["candidates"] else 0
                request(port, "POST", f"/api/sessions/{sid}/answer",
                     {"question": q["number"], "label": label, "seconds": 1.5})
            elif s["status"] == "failed":
                raise RuntimeError(f"serve: session {sid} failed: {s}")
            else:
                time.sleep(0.02)
        else:
            raise RuntimeError(f"serve: session {sid} never finished")


def serve_drive(job, out, kill_at):
    """One server run: sessions driven until done (0) or the server killed at `kill_at` (None)."""
    os.makedirs(out, exist_ok=True)
    errpath = out.rstrip("/") + ".stderr"
    offset = os.path.getsize(errpath) if os.path.exists(errpath) else 0
    t0 = time.time()
    p = job.start(out)
    killed = threading.Event()
    if kill_at is not None:
        def killer():
            time.sleep(max(0.0, kill_at - (time.time() - t0)))
            if p.poll() is None:
                killed.set()
                kill(p)
        threading.Thread(target=killer, daemon=True).start()
    port = serve_port(errpath, offset, p)
    try:
        if port is None:
            raise ServerGone()
        drive_sessions(port, job.episodes)
    except (ServerGone, OSError, http.client.HTTPException, json.JSONDecodeError, TypeError, KeyError):
        if killed.is_set() or p.poll() is not None:
            p.wait()
            if killed.is_set():
                return None
            raise RuntimeError(f"serve: the server ended by itself (see {errpath})")
        raise
    if killed.is_set():
        return None
    kill(p)  # finished: the server is stopped as a person would (its state is all on disk)
    return 0


def same_items(reference, path, c):
    def records(p):
        recs = []
        with open(p, "rb") as f:
            data = f.read()
        if data and not data.endswith(b"\n"):
            c.torn += 1
        for line in data.decode().splitlines():
            try:
                r = json.loads(line)
            except ValueError:
                c.torn += 1
                continue
            r.pop("session", None)
            recs.append(json.dumps(r, sort_keys=True))
        return recs
    a, b = records(reference), records(path)
    c.dupes += len(b) - len(set(b))
    ok = sorted(a) == sorted(b) and len(set(b)) == len(b)
    if not ok:
        log(f"  serve: {path}: {len(b)} records ({len(set(b))} distinct), reference {len(a)}")
    return ok


ServeJob.drive = serve_drive
ServeJob.same_items = staticmethod(same_items)


# ---------------------------------------------------------------------------------------------
# The small world the jobs run on


class Env:
    pass


def sh(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       env=dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1"))
    if r.returncode != 0:
        sys.exit(f"setup failed: {' '.join(cmd)}\n{r.stdout.decode()}")


def make_env(justask, work):
    e = Env()
    e.justask = justask
    e.work = work
    e.data = os.path.join(work, "data")
    e.vocab = os.path.join(work, "vocab.txt")
    dataset_args = ["dataset", "generate", "--houses", "3", "--unseen", "2", "--paths", "3", "--seed", "11",
                    "--threads", "1"]
    e.dataset_args = dataset_args
    if not os.path.exists(os.path.join(e.data, "tasks", "R2R_test_goals.json")):
        sh([justask] + dataset_args + ["--out", e.data])
    tasks = os.path.join(e.data, "tasks")
    e.train = os.path.join(tasks, "R2R_train.json")
    e.val = os.path.join(tasks, "R2R_val_seen.json")
    sh([justask, "vocab", "--tasks", e.train, "--min-count", "1", "--out", e.vocab])
    # The scan with the fewest viewpoints, for the jobs that take one.
    def size(scan):
        with open(os.path.join(e.data, "connectivity", scan + "_connectivity.json")) as f:
            return len(json.load(f))
    e.scan = min(open(os.path.join(e.data, "connectivity", "scans.txt")).read().split(), key=size)
    e.features = os.path.join(work, "features.h5")
    if not os.path.exists(e.features):
        sh([justask, "features", "--dataset", e.data, "--width", "64", "--height", "48", "--threads", "1",
            "--render-threads", "1", "--no-progress", "--out", e.features])
    world = ["--graphs", os.path.join(e.data, "connectivity"), "--vocab", e.vocab]
    e.world = world
    train = ["--threads", "1", "--hidden", "32", "--batch", "4", "--quiet"]
    # Two briefly trained blind agents: the base agent the ASA experiment starts from, and the
    # ASA agent the server runs.
    e.agent = os.path.join(work, "base_agent", "last.pt")
    e.asa = os.path.join(work, "asa_agent", "last.pt")
    for path, policy in ((e.agent, "base"), (e.asa, "asa")):
        if not os.path.exists(path):
            sh([justask, "agent", "train"] + world + train +
               ["--policy", policy, "--train", e.train, "--iterations", "2", "--out", os.path.dirname(path)])
    e.serve_tasks = os.path.join(tasks, "R2R_val_unseen.json")
    return e


def make_jobs(e):
    world, data = e.world, e.data
    train = ["--threads", "1", "--hidden", "32", "--batch", "4", "--quiet"]
    jobs = []

    def add(name, job):
        job.name = name
        jobs.append(job)
    add("dataset", BinaryJob(e, e.dataset_args))
    add("render-dataset", BinaryJob(e, ["render-dataset", "--dataset", data, "--scans", e.scan, "--equirect",
                                        "--width", "64", "--height", "32", "--depth"]))
    features = ["features", "--dataset", data, "--scans", e.scan, "--width", "64", "--height", "48", "--threads",
                "1", "--render-threads", "1", "--no-progress"]
    add("features", FileOutJob(e, features, "f.tsv"))
    add("features-h5", FileOutJob(e, features, "f.h5"))
    add("cnn-train", CnnJob(e, ["cnn", "train", "--dataset", data, "--views", "2", "--epochs", "4", "--batch", "4",
                                "--max-viewpoints", "3", "--threads", "1"], "cnn.checkpoint.pt"))
    add("agent-train", CheckpointJob(e, ["agent", "train"] + world + train +
                                     ["--features", e.features, "--train", e.train, "--val", e.val,
                                      "--iterations", "12", "--eval-every", "3", "--eval-episodes", "4"],
                                     "checkpoint.pt"))
    add("speaker-train", CheckpointJob(e, ["speaker", "train"] + world +
                                       ["--features", e.features, "--train", e.train, "--val", e.val,
                                        "--iterations", "12", "--eval-every", "3", "--batch", "4", "--hidden", "32",
                                        "--word-embedding", "16", "--threads", "1", "--quiet"], "checkpoint.pt"))
    exp = ExperimentJob(e, world + ["--tasks", e.val, "--ask-rewards", "0.1",
                                    "--base", e.agent, "--train-tasks", e.train, "--iterations", "8"])
    add("experiment-asa", exp)
    add("serve", ServeJob(e, 3))
    return jobs


class ExperimentJob(BinaryJob):
    """`experiment asa ... --runs R --out R/results.json`: its runs resume by themselves."""
    def command(self, out, resume):
        os.makedirs(out, exist_ok=True)
        return [self.env.justask, "experiment", "asa"] + self.args + \
            ["--runs", os.path.join(out, "runs"), "--out", os.path.join(out, "results.json")]


# ---------------------------------------------------------------------------------------------
# Full disk


def full_disk(job, work, reference, quick):
    """The job under file-size limits (half and 9/10 of its largest output file, so that the
    work logs and the final writes both meet it): an error naming a file, no complete-looking
    output, and the same result once the limit is lifted. Returns [(limit, message, problems)]."""
    ref = tree(job.compared(reference), reference)
    largest = max(len(v) for v in ref.values()) if ref else 4096
    results = []
    limits = [max(512, largest // 2), max(1024, largest * 9 // 10)]
    for k, limit in enumerate(limits[1:] if quick else limits):
        out = run_dir(work, job, 90 + k)
        shutil.rmtree(out, ignore_errors=True)
        errpath = out + ".stderr"
        if os.path.exists(errpath):
            os.remove(errpath)
        rc = run_to_end(job, out, limit=limit)
        err = open(errpath, "rb").read().decode(errors="replace")
        last = err.strip().splitlines()[-1] if err.strip() else ""
        problems = []
        m = re.match(r"justask: error: (/\S+?):", last)
        if rc != 1:
            problems.append(f"exit status {rc}, expected 1")
        if not m:
            problems.append(f"last message {last!r} does not name a file")
        elif not m.group(1).startswith(out):
            problems.append(f"the message names {m.group(1)}, not a file of {out}")
        # Nothing the limit cut short may look complete: every output file that exists and that
        # the uninterrupted run also wrote must be whole (appended logs aside: they grow).
        got = tree(job.compared(out), out) if os.path.exists(job.compared(out)) else {}
        for rel, data in got.items():
            if rel in ref and data != ref[rel] and not rel.endswith(("log.csv", "log.jsonl")):
                problems.append(f"{rel}: {len(data)} bytes, the complete file has {len(ref[rel])}")
        rc2 = run_to_end(job, out)
        if rc2 != 0:
            problems.append(f"the run after the limit was lifted: exit status {rc2}")
        else:
            diff = differences(ref, tree(job.compared(out), out))
            if diff:
                problems.append(f"after the limit was lifted, differs: {diff[:5]}")
        results.append((limit, last, problems))
    return results


# ---------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--justask", default=os.path.join(ROOT, "build", "app", "justask"))
    ap.add_argument("--work", help="work folder (default: a new one under $TEST_TMPDIR or /tmp)")
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--seed", type=int, default=None, help="default: drawn, and printed")
    ap.add_argument("--jobs", default="", help="comma-separated job names (default: all)")
    ap.add_argument("--full-disk", action="store_true", help="also the full-disk test of the writers")
    ap.add_argument("--no-kills", action="store_true", help="only the full-disk test")
    ap.add_argument("--quick", action="store_true",
                    help="full disk at one limit per job (9/10 of its largest file), for make test")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    a = ap.parse_args()
    seed = a.seed if a.seed is not None else random.SystemRandom().randrange(1, 2**31)
    log(f"kill schedule: seed {seed}, {a.kills} kills per job ({a.justask})")
    base = os.environ.get("TEST_TMPDIR") or tempfile.gettempdir()
    os.makedirs(base, exist_ok=True)
    work = a.work or tempfile.mkdtemp(prefix="justask_kill_", dir=base)
    os.makedirs(work, exist_ok=True)
    t0 = time.time()
    env = make_env(os.path.abspath(a.justask), work)
    log(f"setup: {time.time() - t0:.1f} s in {work}")
    jobs = make_jobs(env)
    if a.jobs:
        names = a.jobs.split(",")
        unknown = set(names) - {j.name for j in jobs}
        if unknown:
            sys.exit(f"unknown jobs: {sorted(unknown)}; known: {[j.name for j in jobs]}")
        jobs = [j for j in jobs if j.name in names]
    failed = []
    rng = random.Random(seed)
    for job in jobs:
        ref = run_dir(work, job, 0)
        shutil.rmtree(ref, ignore_errors=True)
        t = time.time()
        rc = job.drive(ref, None) if hasattr(job, "drive") else run_to_end(job, ref)
        full = time.time() - t
        if rc != 0:
            failed.append(job.name)
            log(f"{job.name}: the uninterrupted run failed ({rc}), see {ref}.stderr")
            continue
        if not a.no_kills:
            t = time.time()
            c = killed_runs(job, work, ref, a.kills, rng, full)
            ok = c.finished == c.equal and c.torn == 0 and c.dupes == 0
            extra = f", torn {c.torn}, duplicated {c.dupes}" if not job.deterministic else ""
            log(f"{job.name}: uninterrupted {full:.1f} s; {c.kills} kills, {c.resumes} resumes, "
                f"{c.equal}/{c.finished} finished runs equal to it{extra} ({time.time() - t:.1f} s) "
                f"{'ok' if ok else 'FAILED'}")
            if not ok:
                failed.append(job.name)
        if a.full_disk and job.name in FULL_DISK_JOBS:
            for limit, msg, problems in full_disk(job, work, ref, a.quick):
                log(f"{job.name}: file-size limit {limit} bytes: {msg!r} {'ok' if not problems else 'FAILED'}")
                for p in problems:
                    log(f"  {p}")
                if problems:
                    failed.append(f"{job.name} (full disk at {limit} bytes)")
    log(f"total {time.time() - t0:.1f} s; seed {seed}")
    if failed:
        log(f"FAILED: {', '.join(failed)} (work folder kept: {work})")
        sys.exit(1)
    if not a.keep and not a.work:
        shutil.rmtree(work, ignore_errors=True)


FULL_DISK_JOBS = {"dataset", "render-dataset", "features", "features-h5", "agent-train", "speaker-train",
                  "cnn-train"}

if __name__ == "__main__":
    main()
