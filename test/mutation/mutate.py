#!/usr/bin/env python3
"""mutate.py - operator mutation testing of firmware/*.c against the C unit tests.

  mutate.py [--files F ...] [--changed] [--jobs N] [--timeout-factor K] [--list]

For each mutant (mutants.py) of each file: the one object it touches is
compiled again with the firmware's own compile command (asked of make, so
the flags are the build's), and only the unit tests that execute the mutated
line (the coverage map, build/cov/testmap.json) are linked against it and
run, fastest first; the first failure kills the mutant.  A mutant whose
object is byte-identical to the original's is equivalent by construction
(the compiler removed the difference, or the code is not compiled here),
one that does not compile is invalid; neither is counted.  A mutant no test
executes survives.  The mutants of the kernels this CPU cannot execute (the
functions test/coverage/gate.toml leaves out of coverage by name, [[isa]], and
the helpers only they call, [[mutation.isa]]) are not run: counted apart
("isa") and listed in the report.  Each test has a timeout of K times its own run time
(at least 5 s): a mutant that hangs is killed by it.

Results are cached in build/mutation/cache.json, so an interrupted run
resumes and a rerun without changes costs nothing: a kill under the key of
the mutated source and every firmware source (it holds while the killing
test exists), any other result under that and every test source (it is
tried again when a test changes).  Survivors listed in
test/mutation/equivalent.txt (with the reason) are not counted either; a
survivor not listed fails the run, and so does a score below
--min-score (default 95 %).

--changed: only the mutants on the lines a change added or altered in the
firmware/*.c files it touches, the change being the difference between the
work tree and BASE: the merge base with main when HEAD is not main's
commit, else the last commit (HEAD~1), so that a fresh clone of main in CI
checks the last commit.  --max N: at most N mutants, every k-th (make test
uses it so that a change to every file does not take an hour).
Exit status: 0 passed, 1 failed (survivors, score), 2 bad usage.
"""
import argparse
import concurrent.futures as cf
import fnmatch
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mutants as mutlib  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
WORK = Path(os.environ.get("HYQ_MUTATION_DIR", BUILD / "mutation")).resolve()  # results, cache, scratch
GATE = ROOT / "test/coverage/gate.toml"
EQUIV = ROOT / "test/mutation/equivalent.txt"
MAP = BUILD / "cov/testmap.json"


def die(msg):
    print(f"mutate: {msg}", file=sys.stderr)
    sys.exit(2)


def make_commands(target, source):
    """The commands make would run to rebuild target if source changed."""
    out = subprocess.run(["make", "-s", "-n", "--no-print-directory", "-W", source, target],
                         cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        die(f"make -n {target} failed: {out.stderr.strip()}")
    return [ln for ln in out.stdout.splitlines() if ln.strip() and not ln.startswith(("make", "mkdir", "@"))]


def strip_dep_flags(argv):
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
            continue
        if a in ("-MMD", "-MP"):
            continue
        if a in ("-MF", "-MT"):
            skip = True
            continue
        out.append(a)
    return out


class Build:
    """The compile command of each firmware object and the link of each test."""

    def __init__(self):
        self.obj_cmd = {}
        self.links = {}  # test name -> link argv with {MUT} and {OUT} placeholders
        self.lock = threading.Lock()
        (WORK / "tests").mkdir(parents=True, exist_ok=True)

    def link_cmd(self, name):
        """The link of test `name` with a mutant object; its own object is compiled on first use."""
        with self.lock:
            if name not in self.links:
                self.links[name] = self._prepare(name)
            return self.links[name]

    @staticmethod
    def _prepare(name):
        src = f"test/c/{name}.c"
        cmds = make_commands(f"build/test/{name}", src)
        cmds = [shlex.split(c) for c in cmds if src in c or "-o build/test/" in c]
        obj = WORK / "tests" / f"{name}.o"
        if len(cmds) == 1:  # compile and link in one: split it
            argv = strip_dep_flags(cmds[0])
            libs = [a for a in argv if a.endswith(".a") or a.startswith("-l")]
            o = argv.index("-o")
            comp = [a for i, a in enumerate(argv) if a not in libs and i not in (o, o + 1)]
            run(comp + ["-c", "-o", str(obj)])
            return [argv[0], str(obj), "{MUT}", "-o", "{OUT}"] + libs
        comp = strip_dep_flags(cmds[0])  # compile to $@.o, then link it
        comp[comp.index("-o") + 1] = str(obj)
        run(comp)
        link = strip_dep_flags(cmds[-1])
        i = link.index(f"build/test/{name}.o")
        link[i:i + 1] = [str(obj), "{MUT}"]
        link[link.index("-o") + 1] = "{OUT}"
        return link

    def compile_cmd(self, fw_file):
        with self.lock:
            return self._compile_cmd(fw_file)

    def _compile_cmd(self, fw_file):
        if fw_file not in self.obj_cmd:
            obj = "build/" + fw_file[:-2] + ".o"
            cmds = [shlex.split(c) for c in make_commands(obj, fw_file) if f"-c {fw_file}" in c]
            if len(cmds) != 1:
                die(f"no compile command for {fw_file} from make")
            self.obj_cmd[fw_file] = strip_dep_flags(cmds[0])
        return self.obj_cmd[fw_file]


def run(argv, **kw):
    r = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        die(f"command failed: {' '.join(argv)}\n{r.stderr}")
    return r


def sha(*parts):
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else p.encode())
        h.update(b"\0")
    return h.hexdigest()


def changed_files():
    def git(*a):
        r = subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else ""
    head = git("rev-parse", "HEAD")
    base = git("merge-base", "HEAD", "main") if git("rev-parse", "--verify", "-q", "main") else ""
    if not base or base == head:
        base = git("rev-parse", "--verify", "-q", "HEAD~1")
    if not base:
        die("--changed: no main branch and no previous commit to compare with")
    names = sorted(n for n in git("diff", "--name-only", base, "--", "firmware/*.c").split() if (ROOT / n).exists())
    lines = {}
    for n in names:  # the lines of the work tree's version that the change added or altered
        for h in re.finditer(r"^@@ -\S+ \+(\d+)(?:,(\d+))? @@", git("diff", "-U0", base, "--", n), re.M):
            start, count = int(h.group(1)), int(h.group(2) or 1)
            lines.setdefault(n, set()).update(range(start, start + count))
    return base, names, lines


def split_isa(muts, gate):
    """The mutants to run, and those of the kernels this CPU cannot execute, which are not
    run: gate.toml's [[isa]] (what coverage leaves out, by file and function) and
    [[mutation.isa]] (the helpers only those kernels call, which gcov sees inlined)."""
    isa = gate.get("isa", []) + gate.get("mutation", {}).get("isa", [])
    run, out = [], []
    for m in muts:
        e = next((e for e in isa if fnmatch.fnmatchcase(m.file, e["file"])
                  and fnmatch.fnmatchcase(m.func, e["function"])), None)
        (run if e is None else out).append((m, e))
    return [m for m, _ in run], out


def load_equivalents():
    eq = {}
    if EQUIV.exists():
        for ln in EQUIV.read_text().splitlines():
            if ln.strip() and not ln.startswith("#"):
                name, _, why = ln.partition("  # ")
                if not why.strip():
                    die(f"{EQUIV.name}: an entry without its reason ('  # why'): {ln}")
                eq[name.strip()] = why.strip()
    return eq


class Worker:
    """One directory per thread: the mutated file, its object, the test programs."""

    def __init__(self, idx, build, timeouts):
        self.dir = WORK / f"w{idx}"
        shutil.rmtree(self.dir, ignore_errors=True)
        (self.dir / "firmware").mkdir(parents=True)
        self.build, self.timeouts = build, timeouts
        self.pristine = {}

    def compile(self, fw_file, text):
        """The object of fw_file with this text (bytes), or None if it does not compile."""
        src = self.dir / fw_file
        src.write_bytes(text)
        obj = self.dir / "mut.o"
        argv = list(self.build.compile_cmd(fw_file))
        argv[argv.index(fw_file)] = str(src.relative_to(ROOT))
        argv[argv.index("-o") + 1] = str(obj)
        # No debug info: it would differ with the columns of a mutation.  No
        # -Werror: a warning (parentheses, an unused parameter) does not make
        # a mutant less of a program.
        argv += ["-g0", "-Wno-error", "-w"]
        r = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
        if r.returncode != 0:
            errs = [ln for ln in r.stderr.splitlines() if "error" in ln]
            self.error = (errs or ["?"])[0].split("error: ")[-1][:160]
            return None
        return obj.read_bytes()

    def original(self, fw_file):
        if fw_file not in self.pristine:
            o = self.compile(fw_file, (ROOT / fw_file).read_bytes())
            if o is None:
                die(f"{fw_file} does not compile as it is")
            self.pristine[fw_file] = o
        return self.pristine[fw_file]

    def test(self, m, src, tests):
        orig = self.original(m.file)
        obj = self.compile(m.file, m.apply(src))
        if obj is None:
            return {"status": "invalid", "why": self.error}
        if obj == orig:
            return {"status": "identical"}
        (self.dir / "mut.o").write_bytes(obj)
        if not tests:
            return {"status": "survived", "why": "no test executes this line"}
        for t in tests:
            exe = self.dir / t
            link = [a.replace("{MUT}", str(self.dir / "mut.o")).replace("{OUT}", str(exe))
                    for a in self.build.link_cmd(t)]
            r = subprocess.run(link, cwd=ROOT, capture_output=True, text=True)
            if r.returncode != 0:
                return {"status": "invalid", "why": f"link {t}: {r.stderr.strip()[:200]}"}
            try:
                r = subprocess.run([str(exe)], cwd=ROOT, capture_output=True, timeout=self.timeouts[t],
                                   env=dict(os.environ, HYQ_URDF="sim_bridge/model/hyq.urdf"))
            except subprocess.TimeoutExpired:
                return {"status": "killed", "by": t, "how": "timeout"}
            if r.returncode != 0:
                return {"status": "killed", "by": t, "how": f"exit {r.returncode}"}
        return {"status": "survived", "why": f"{len(tests)} tests pass"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--files", nargs="*", help="firmware/*.c files (default: all, or --changed)")
    ap.add_argument("--changed", action="store_true", help="only the files the change touches (see above)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout-factor", type=float, default=10.0)
    ap.add_argument("--min-score", type=float, default=95.0)
    ap.add_argument("--list", action="store_true", help="print the mutants and stop")
    ap.add_argument("--max", type=int, default=0, help="at most this many mutants, evenly spread (0: all)")
    ap.add_argument("--cached", action="store_true", help="report the cached results only, run nothing")
    ap.add_argument("--report", default=str(WORK / "report.json"))
    a = ap.parse_args()

    gate = tomllib.loads(GATE.read_text())
    # coverage's pending files, and those whose mutants are not run yet ([mutation] pending:
    # make mutation reports them, make mutation-diff leaves them out)
    not_run = set(gate.get("mutation", {}).get("pending", []))
    pending = set(gate["pending"]["files"]) | not_run
    changed = None
    if a.changed:
        base, files, changed = changed_files()
        print(f"mutate: change = work tree vs {base[:12]}: {len(files)} firmware file(s) {' '.join(files)}")
    elif a.files:
        files = a.files
    else:
        files = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "firmware").glob("*.c"))
    for f in files:
        if not re.fullmatch(r"firmware/[\w-]+\.c", f) or not (ROOT / f).exists():
            die(f"not a firmware/*.c file: {f}")
    muts = []
    for f in files:
        muts += mutlib.find(f, (ROOT / f).read_bytes())
    muts, isa_out = split_isa(muts, gate)
    if changed is not None:
        muts = [m for m in muts if m.line in changed.get(m.file, ()) and m.file not in not_run]
    if a.max and len(muts) > a.max:  # an even, deterministic sample: every k-th
        step = len(muts) / a.max
        print(f"mutate: {len(muts)} mutants, more than --max {a.max}: every {step:.1f}th "
              f"(make mutation runs them all)")
        muts = [muts[int(i * step)] for i in range(a.max)]
    if a.list:
        for m in muts:
            print(f"{m.file}:{m.line}:{m.col}  {m.name}")
        return 0
    if not MAP.exists():
        die(f"{MAP} is missing: make coverage-map")
    cmap = json.loads(MAP.read_text())
    timeouts = {t: max(5.0, a.timeout_factor * s) for t, s in cmap["seconds"].items()}
    tests_by_line = {}
    for t, files_lines in cmap["lines"].items():
        for f, lines in files_lines.items():
            for ln in lines:
                tests_by_line.setdefault((f, ln), []).append(t)
    for k in tests_by_line:
        tests_by_line[k].sort(key=lambda t: cmap["seconds"][t])

    def tests_of(m):
        """The tests that execute m's line; gcov counts a statement on its first line, and a
        declaration without code (an array's size) on none: then those of its function."""
        got = tests_by_line.get((m.file, m.line)) or tests_by_line.get((m.file, m.stmt_line))
        if got or not m.func_lines:
            return got or []
        lo, hi = m.func_lines
        return sorted({t for ln in range(lo, hi + 1) for t in tests_by_line.get((m.file, ln), ())},
                      key=lambda t: cmap["seconds"][t])

    firmware = sha(*[p.read_bytes() for p in sorted((ROOT / "firmware").glob("*.[ch]"))])
    tests_src = sha(*[p.read_bytes() for p in sorted((ROOT / "test/c").glob("*.[ch]"))])
    WORK.mkdir(parents=True, exist_ok=True)
    cache_path = WORK / "cache.json"
    cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    srcs = {f: (ROOT / f).read_bytes() for f in files}
    todo = []
    results = {}
    for m in muts:
        # A kill holds while the firmware is the same and its test exists;
        # any other result is tried again when a test changes.
        key_fw = sha(m.file, m.apply(srcs[m.file]), firmware)
        key = sha(key_fw, tests_src)
        hit = cache.get(key) or cache.get(key_fw)
        if hit and (hit["status"] != "killed" or hit["by"] in cmap["seconds"]):
            results[m.name] = hit
        else:
            todo.append((m, key, key_fw))
    print(f"mutate: {len(muts)} mutants in {len(files)} file(s), {len(muts) - len(todo)} cached, "
          f"{len(todo)} to run on {a.jobs} core(s)", flush=True)
    if a.cached:
        muts = [m for m in muts if m.name in results]
        todo = []

    build = Build()
    lock = threading.Lock()
    local = threading.local()
    counter = iter(range(a.jobs))
    done = [0]
    t0 = time.time()
    last = [t0]

    def one(item):
        m, key, key_fw = item
        if not hasattr(local, "w"):
            local.w = Worker(next(counter), build, timeouts)
        r = local.w.test(m, srcs[m.file], tests_of(m))
        r["line"] = m.line
        with lock:
            cache[key_fw if r["status"] == "killed" else key] = r
            results[m.name] = r
            done[0] += 1
            now = time.time()
            if now - last[0] >= 15 or done[0] == len(todo):
                last[0] = now
                cache_path.write_text(json.dumps(cache))
                left = (now - t0) / done[0] * (len(todo) - done[0])
                n = {s: sum(1 for x in results.values() if x["status"] == s) for s in ("killed", "survived")}
                print(f"mutate: {done[0]}/{len(todo)} run, {n['killed']} killed, {n['survived']} survived "
                      f"so far; {int(now - t0)} s, ~{int(left / 60)} min {int(left % 60)} s left", flush=True)

    if todo:
        with cf.ThreadPoolExecutor(a.jobs) as ex:
            list(ex.map(one, todo))
        cache_path.write_text(json.dumps(cache))
    return report(muts, results, pending, load_equivalents(), a, isa_out)


def report(muts, results, pending, equiv, a, isa_out=()):
    per = {}
    for m, _ in isa_out:
        per.setdefault(m.file, {"killed": 0, "survived": 0, "equivalent": 0, "identical": 0, "invalid": 0,
                                "isa": 0})["isa"] += 1
    unlisted = []
    for m in muts:
        r = results[m.name]
        s = r["status"]
        if s == "survived" and m.name in equiv:
            s = "equivalent"
        st = per.setdefault(m.file, {"killed": 0, "survived": 0, "equivalent": 0, "identical": 0, "invalid": 0,
                                     "isa": 0})
        st[s] += 1
        if s == "survived":
            unlisted.append((m, r))
    stale = sorted(set(equiv) - {m.name for m in muts if results[m.name]["status"] == "survived"}
                   - {n for n in equiv if n.split(":")[0] not in per})
    print(f"{'file':28} {'mutants':>7} {'killed':>6} {'surv.':>5} {'equiv.':>6} {'ident.':>6} {'inval.':>6} "
          f"{'isa':>5} {'score':>6}")
    gated_k = gated_s = 0
    for f, st in sorted(per.items()):
        n = sum(st.values())
        den = st["killed"] + st["survived"]
        score = 100.0 * st["killed"] / den if den else 100.0
        tag = "  (pending: not gated)" if f in pending else ""
        if f not in pending:
            gated_k += st["killed"]
            gated_s += st["survived"]
        print(f"{f:28} {n:7} {st['killed']:6} {st['survived']:5} {st['equivalent']:6} {st['identical']:6} "
              f"{st['invalid']:6} {st['isa']:5} {score:5.1f}%{tag}")
    den = gated_k + gated_s
    score = 100.0 * gated_k / den if den else 100.0
    print(f"mutation score (gated files): {score:.1f} % ({gated_k} killed of {den})")
    Path(a.report).write_text(json.dumps({"files": per, "score": score,
                                          "survivors": [dict(r, name=m.name) for m, r in unlisted],
                                          "isa": [{"name": m.name, "line": m.line, "why": e["why"]}
                                                  for m, e in isa_out]},
                                         indent=1))
    if isa_out:
        fns = sorted({(m.file, m.func) for m, _ in isa_out})
        print(f"not run: {len(isa_out)} mutants of {len(fns)} function(s) this CPU cannot execute "
              f"(gate.toml [[isa]], [[mutation.isa]]): " + ", ".join(f"{f.split('/')[-1]}:{fn}" for f, fn in fns))
    bad = [(m, r) for m, r in unlisted if m.file not in pending]
    for m, r in bad:
        print(f"  survived: {m.file}:{m.line}: {m.name}  ({r.get('why', '')})")
    for n in stale:
        print(f"mutate: warning: listed as equivalent but not a survivor (now killed or gone): {n}")
    if bad or score < a.min_score:
        print(f"mutate: FAILED: {len(bad)} survivor(s) neither killed nor listed in {EQUIV.relative_to(ROOT)}"
              f"{'' if score >= a.min_score else f', score below {a.min_score} %'}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
