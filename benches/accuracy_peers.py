#!/usr/bin/env python3
"""Peer images and times for whitted's accuracy report: POV-Ray 3.7 and Mitsuba 3 (LLVM).

Usage:  benches/accuracy_peers.sh [--out DIR] [--height H] [--spp 1,4,16] [--reps 5] [--rounds 3]
            SCENE.toml...
        benches/accuracy_peers.sh --self-check [--out DIR] [--height H] SCENE.toml...
Example:
        benches/accuracy_peers.sh --reps 2 --rounds 2 scenes/four_orbs.toml
        -> accuracy/four_orbs/peers/peers.csv, povray-{1,4,16}spp.exr, mitsuba-{1,4,16}spp.exr

Each scene is rendered by the two peers of the peers kit (../shared/peers beside the checkout, or
$PEERS; its toml2pov.py and toml2mitsuba.py convert whitted's TOML) at every --spp, at whitted
accuracy's size: height H (default 128), width round(H * W/Hs) from the scene's own [render] size,
the camera keeping its vertical field of view; depth = the scene's max_depth; 2 threads each.
  POV-Ray  toml2pov's SDL and command, with +FE (OpenEXR) and File_Gamma=1.0 instead of a PNG:
           the EXR is linear and NOT clamped (values above 1 survive), but POV-Ray 3.7 writes it
           as half floats (OpenEXR's Rgba: 11 significant bits, relative step 2^-11), never f32.
           Samples: toml2pov.aa_flags (1 -> -A, the pixel centre; N = n*n -> +A0.0 +AM1 +Rn -J).
           POV's method 1 averages the pixel-centre ray WITH the n x n grid (tracetask.cpp:
           col /= aaDepth^2 + 1), so "4 spp" is 5 rays per pixel and "16 spp" 17 rays, the
           centre weighted like one grid point; the CSV's note says so. Timer: POV's own
           "Trace Time" (parse time and the process start left out), as sidebyside.py does.
  Mitsuba  llvm_ad_rgb with the kit's Whitted integrator, one worker process per scene kept alive
           across rounds; one scene built per spp (toml2mitsuba.scene_dict picks the sampler
           from spp and sets its sample_count to it: a scene built for 1 spp and rendered with
           mi.render(spp=N) gives an unjittered grid instead, not the scene's sampler), rendered
           with mi.render(scene, spp=N, seed); the saved image uses seed 0, so it is the same on
           every run. Timer: wall time of a warm mi.render + dr.eval + dr.sync_thread, after one
           untimed first render (trace + LLVM compile, or a ~/.drjit cache hit).
Timing: per scene, one untimed warm-up of every (renderer, spp), whose image is the one kept;
then ROUNDS x REPS timed runs of each, interleaved: every rep runs each (renderer, spp) once, in an
order that rotates by one every rep (and so between rounds), so machine noise hits all alike.
Output in DIR/<scene stem>/peers/: povray-<N>spp.exr, mitsuba-<N>spp.exr (linear RGB, no tone map,
no gamma) and peers.csv, one row per (renderer, spp):
  renderer,version,samples,max_depth,width,height,ms_min,ms,ms_max,runs,timer,image,note
  (ms_min/ms/ms_max: min/median/max of the runs in ms; timer pov-trace-time or wall; image: the
  EXR's name in peers/; note: free text without commas; RFC 4180 quoting, as the version of
  Mitsuba holds a comma). A peer that is missing, fails or cannot express the scene gets no row and a line on stderr;
a scene neither peer rendered gets no peers.csv (a stale one is removed).
Self-check: every image is read back before its row is written (size = the requested size, 3
channels, all values finite); a failing one loses its row and the exit status is 1. --self-check
runs only that check on what DIR holds for the scenes named, and exits 1 naming any bad file.
"""
import argparse, csv, json, math, os, subprocess, sys, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KIT = os.path.abspath(os.environ.get("PEERS") or os.path.join(ROOT, "..", "shared", "peers"))
sys.path.insert(0, KIT)
try:  # the kit's modules, imported rather than copied so the conversion stays the kit's
    import whitted_toml as wt
    import toml2pov
    from sidebyside import uptime, stats
except ImportError as e:
    sys.exit("accuracy_peers: the peers kit is not at %s (set PEERS): %s" % (KIT, e))

HEADER = ["renderer", "version", "samples", "max_depth", "width", "height", "ms_min", "ms", "ms_max", "runs",
          "timer", "image", "note"]
RENDERERS = ("povray", "mitsuba")
THREADS = 2
TIMER = {"povray": "pov-trace-time", "mitsuba": "wall"}


def say_err(msg):
    sys.stderr.write("accuracy_peers: %s\n" % msg)
    sys.stderr.flush()


def compiling():
    return any(subprocess.run(["pgrep", "-x", c], stdout=subprocess.DEVNULL).returncode == 0
               for c in ("rustc", "cc1", "cc1plus"))


def frame_size(path, height):
    """whitted's Scene::width_for_height: round(height * (W / H)), at least 1. Rust's f64::round
    rounds halves away from zero, Python's round() to even: floor(x + 0.5) matches for x > 0."""
    own = wt.resolve(path)
    return max(1, math.floor(height * (own["width"] / own["height"]) + 0.5)), height


def image_name(renderer, n):
    return "%s-%dspp.exr" % (renderer, n)


def check_exr(path, w, h):
    """None if PATH is a w x h image of >= 3 channels and finite values, else why not (the
    negative control: the report must never read a wrong-size or NaN image as a peer's)."""
    if not os.path.isfile(path):
        return "missing"
    try:
        import numpy as np
        import mitsuba as mi  # its Bitmap reads EXR (the kit avoids the openexr package too)
        b = mi.Bitmap(path)
    except Exception as e:
        return "cannot read it: %s: %s" % (type(e).__name__, (str(e).strip().splitlines() or [""])[-1])
    if (b.width(), b.height()) != (w, h):
        return "size %dx%d, expected %dx%d" % (b.width(), b.height(), w, h)
    if b.channel_count() < 3:
        return "%d channel(s), expected RGB" % b.channel_count()
    a = np.array(b, dtype=np.float64)
    bad = int((~np.isfinite(a)).sum())
    return "%d non-finite value(s)" % bad if bad else None


# ------------------------------------------------------------------------------ Mitsuba worker
def mitsuba_worker(scene_path, width, height, spps, outdir):
    """Child process (one per scene, so the LLVM kernels stay compiled across rounds): builds one
    scene per spp, renders each once (untimed; seed 0; saved as mitsuba-<N>spp.exr), then times
    renders on request. Protocol: '@@ {json}' lines on stdout; stdin takes 'render N', 'quit'."""
    def say(**kw):
        print("@@ " + json.dumps(kw), flush=True)
    try:
        import numpy as np
        import toml2mitsuba as tm  # sets DRJIT_LIBLLVM_PATH to LLVM 19 when present (kit README)
        mi, dr = tm.init("llvm_ad_rgb", THREADS)
        sc = tm.load(scene_path, width=width, height=height)
        if sum(sc["skipped"].values()):
            say(error="the converter cannot express %s" % " ".join("%s x%d" % kv for kv in sorted(sc["skipped"].items())))
            return

        def render(scene, n, seed):
            t = time.perf_counter()
            img = mi.render(scene, spp=n, seed=seed)
            dr.eval(img)
            dr.sync_thread()
            return img, (time.perf_counter() - t) * 1e3
        scenes, info = {}, {}
        for n in spps:
            scenes[n] = tm.build(sc, n)  # (scene, shadow scene): both must stay alive
            img, first_ms = render(scenes[n][0], n, 0)
            a = np.array(img, dtype=np.float32)[..., :3]  # drop alpha if the film has one
            mi.Bitmap(np.ascontiguousarray(a)).write(os.path.join(outdir, image_name("mitsuba", n)))
            samp = tm.scene_dict(mi, sc, n, {"type": "direct"})["sensor"]["sampler"]
            info[n] = {"first_ms": first_ms,
                       "sampler": samp["type"] + ("" if samp.get("jitter", True) else " no jitter"),
                       "count": int(scenes[n][0].sensors()[0].sampler().sample_count())}
        import mitsuba, drjit
        say(ready=True, info=info, version="Mitsuba %s (drjit %s, llvm_ad_rgb)" % (mitsuba.__version__, drjit.__version__))
    except BaseException as e:  # report, never leave the parent waiting
        say(error="%s: %s" % (type(e).__name__, (str(e).strip().splitlines() or [""])[-1]))
        return
    seed = 0
    for line in sys.stdin:
        cmd = line.split()
        if cmd and cmd[0] == "render":
            seed += 1  # timed runs vary the seed, as sidebyside.py does; the kept image is seed 0
            _, ms = render(scenes[int(cmd[1])][0], int(cmd[1]), seed)
            say(ms=ms)
        elif cmd and cmd[0] == "quit":
            break


class MitsubaWorker:
    def __init__(self, path, w, h, spps, outdir, log_path):
        self.log_path, self.log = log_path, open(log_path, "w")
        self.p = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--mitsuba-worker", path, str(w), str(h),
                                   ",".join(map(str, spps)), outdir], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=self.log, text=True, cwd=KIT)
        self.info = self._read()

    def _read(self):
        for line in self.p.stdout:
            if line.startswith("@@ "):
                return json.loads(line[3:])
        rc = self.p.wait()
        self.log.flush()
        tail = [l.strip() for l in open(self.log_path, errors="replace") if l.strip()][-2:]
        return {"error": "Mitsuba worker exited (rc %s): %s" % (rc, " | ".join(tail) or "no output")}

    def render(self, n):
        try:
            self.p.stdin.write("render %d\n" % n)
            self.p.stdin.flush()
        except OSError as e:
            raise RuntimeError("Mitsuba worker gone: %s" % e)
        r = self._read()
        if "ms" not in r:
            raise RuntimeError(r.get("error", "Mitsuba worker: bad reply"))
        return r["ms"]

    def close(self):
        if self.p.poll() is None:
            try:
                self.p.stdin.write("quit\n")
                self.p.stdin.flush()
                self.p.wait(timeout=20)
            except (OSError, subprocess.TimeoutExpired):
                self.p.kill()
                self.p.wait()
        self.log.close()


# ------------------------------------------------------------------------------------- POV-Ray
def pov_exr_command(sc, pov, exr):
    """toml2pov's command with the PNG swapped for a linear EXR: +FE, and File_Gamma forced to 1.0
    (pov_command sets it from the scene's gamma, which is right for a PNG only)."""
    cmd = ["+FE" if c == "+FN" else "File_Gamma=1.0" if c.startswith("File_Gamma=") else c
           for c in toml2pov.pov_command(sc, pov, exr, THREADS, 0.0)]
    assert "+FE" in cmd and "File_Gamma=1.0" in cmd and "+WT%d" % THREADS in cmd, cmd
    return cmd


def run_pov(cmd):
    try:
        return toml2pov.run_pov(cmd)["trace_s"] * 1e3
    except SystemExit as e:  # run_pov exits (after printing POV's log) when a render fails
        raise RuntimeError(str(e))


def pov_note(n):
    if n <= 1:
        return "%d threads; -A: the pixel centre; half-float EXR" % THREADS
    g = max(2, round(math.sqrt(n)))
    return ("%d threads; +A0.0 +AM1 +R%d -J: the centre ray averaged with a %dx%d grid = %d rays per pixel; "
            "half-float EXR" % (THREADS, g, g, g, g * g + 1))


# ----------------------------------------------------------------------------------- one scene
def run_scene(path, a, spps, pov_version, work):
    """Renders and times one scene; returns (summary text, whether every image passed)."""
    stem = os.path.splitext(os.path.basename(path))[0]
    outdir = os.path.join(a.out, stem, "peers")
    os.makedirs(outdir, exist_ok=True)
    csv_path = os.path.join(outdir, "peers.csv")
    for f in [csv_path] + [os.path.join(outdir, image_name(k, n)) for k in RENDERERS for n in spps]:
        if os.path.exists(f):  # nothing stale may pass for this run's output
            os.remove(f)
    W, H = frame_size(path, a.height)
    scs = {n: wt.resolve(path, spp=n, width=W, height=H) for n in spps}
    sc = scs[spps[0]]
    depth = sc["max_depth"]
    print("scene %s: %dx%d, depth %d, spp %s" % (stem, W, H, depth, ",".join(map(str, spps))), flush=True)
    reason = {}
    if sum(sc["skipped"].values()):
        wt.report(sc, "accuracy_peers")  # names the skipped types on stderr
        reason["povray"] = reason["mitsuba"] = "the converters cannot express %s" % " ".join(
            "%s x%d" % kv for kv in sorted(sc["skipped"].items()))
    if pov_version is None:
        reason.setdefault("povray", "povray is not on PATH (apt-get install povray)")
    jobs, times, version, note, worker = [], {}, {}, {}, None
    try:
        if "povray" not in reason:
            pov = os.path.join(work, stem + ".pov")
            with open(pov, "w") as f:
                f.write(toml2pov.scene_to_pov(sc))
            scratch = os.path.join(work, stem + "-timed.exr")  # the timed runs' images are thrown away
            cmds = {}
            for n in spps:
                try:  # the warm-up: untimed, its image is the one kept (POV is deterministic)
                    run_pov(pov_exr_command(scs[n], pov, os.path.join(outdir, image_name("povray", n))))
                    cmds[("povray", n)] = pov_exr_command(scs[n], pov, scratch)
                    jobs.append(("povray", n))
                    version[("povray", n)], note[("povray", n)] = pov_version, pov_note(n)
                except RuntimeError as e:
                    reason[("povray", n)] = str(e)
        if "mitsuba" not in reason:
            print("  Mitsuba: building and first renders ...", flush=True)
            worker = MitsubaWorker(os.path.abspath(path), W, H, spps, os.path.abspath(outdir),
                                   os.path.join(work, stem + "-mitsuba.log"))
            if "error" in worker.info:
                reason["mitsuba"] = worker.info["error"]
            else:
                for n in spps:
                    i = worker.info["info"][str(n)]
                    jobs.append(("mitsuba", n))
                    version[("mitsuba", n)] = worker.info["version"]
                    note[("mitsuba", n)] = (
                        "%d threads; %s sampler with %d samples; mi.render seed 0; first render %.0f ms"
                        % (THREADS, i["sampler"], i["count"], i["first_ms"]))
        times = {j: [] for j in jobs}
        live = list(jobs)
        for rnd in range(a.rounds if jobs else 0):
            for rep in range(a.reps):
                k = (rnd * a.reps + rep) % max(1, len(live))
                for j in live[k:] + live[:k]:
                    if j in reason:
                        continue
                    try:
                        times[j].append(run_pov(cmds[j]) if j[0] == "povray" else worker.render(j[1]))
                    except RuntimeError as e:
                        reason[j] = str(e)
            print("  round %d/%d: %s" % (rnd + 1, a.rounds, "  ".join(
                "%s %dspp %s" % (j[0], j[1], " ".join("%.1f" % t for t in times[j][-a.reps:]) or "n/a")
                for j in jobs)), flush=True)
    finally:
        if worker:
            worker.close()
    for k, why in reason.items():
        say_err("%s: %s%s: no row: %s" % (stem, k if isinstance(k, str) else k[0],
                                          "" if isinstance(k, str) else " %dspp" % k[1], why))
    rows, ok = [], True
    for j in jobs:
        if j in reason or not times[j]:
            continue
        img = os.path.join(outdir, image_name(*j))
        bad = check_exr(img, W, H)
        if bad:
            say_err("self-check: %s: %s: no row" % (img, bad))
            ok = False
            continue
        lo, med, hi = stats(times[j])
        rows.append({"renderer": j[0], "version": version[j], "samples": j[1], "max_depth": depth, "width": W,
                     "height": H, "ms_min": "%.3f" % lo, "ms": "%.3f" % med, "ms_max": "%.3f" % hi,
                     "runs": len(times[j]), "timer": TIMER[j[0]], "image": image_name(*j),
                     "note": note[j].replace(",", ";")})
    if not rows:
        say_err("%s: neither peer rendered it: no peers.csv" % stem)
        return "SUMMARY accuracy_peers %s: no peer rendered it -> no %s" % (stem, csv_path), ok
    with open(csv_path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=HEADER)  # RFC 4180 quoting (the version has a comma)
        w.writeheader()
        w.writerows(rows)
    os.replace(csv_path + ".tmp", csv_path)
    return "SUMMARY accuracy_peers %s: %s -> %s" % (stem, " ".join(
        "%s %dspp %s ms [%s-%s]" % (r["renderer"], r["samples"], "%.1f" % float(r["ms"]), "%.1f" % float(r["ms_min"]),
                                    "%.1f" % float(r["ms_max"])) for r in rows), csv_path), ok


# ---------------------------------------------------------------------------------- self-check
def self_check(a):
    """Checks what DIR holds for each scene: peers.csv's header, and every row's image against
    the size this --height asks for. Exits 1 naming each bad file."""
    bad = 0
    for path in a.scenes:
        stem = os.path.splitext(os.path.basename(path))[0]
        outdir = os.path.join(a.out, stem, "peers")
        csv_path = os.path.join(outdir, "peers.csv")
        W, H = frame_size(path, a.height)
        try:
            with open(csv_path, newline="") as f:
                r = csv.reader(f)
                header, rows = next(r), [dict(zip(HEADER, row)) for row in r]
        except (OSError, StopIteration) as e:
            say_err("self-check: %s: %s" % (csv_path, e))
            bad += 1
            continue
        if header != HEADER:
            say_err("self-check: %s: header %s, expected %s" % (csv_path, ",".join(header), ",".join(HEADER)))
            bad += 1
            continue
        for row in rows:
            img = os.path.join(outdir, row["image"])
            why = check_exr(img, W, H)
            if not why and (int(row["width"]), int(row["height"])) != (W, H):
                why = "the CSV says %sx%s, expected %dx%d" % (row["width"], row["height"], W, H)
            if not why and not float(row["ms_min"]) <= float(row["ms"]) <= float(row["ms_max"]):
                why = "ms_min <= ms <= ms_max fails in the CSV"
            if why:
                say_err("self-check: %s: %s" % (img, why))
                bad += 1
            else:
                print("self-check ok: %s (%dx%d, %s %s spp)" % (img, W, H, row["renderer"], row["samples"]))
    return 1 if bad else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 1)[1])
    ap.add_argument("--out", default="accuracy", help="each scene's files go to OUT/<scene stem>/peers/ (default accuracy)")
    ap.add_argument("--height", type=int, default=128,
                    help="image height; the width follows the scene's aspect (default 128)")
    ap.add_argument("--spp", default="1,4,16", help="samples per pixel, comma-separated (default 1,4,16)")
    ap.add_argument("--reps", type=int, default=5, help="timed runs of each (renderer, spp) per round (default 5)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds (default 3)")
    ap.add_argument("--self-check", action="store_true", help="only check the images DIR holds for these scenes")
    ap.add_argument("scenes", nargs="+", metavar="SCENE.toml")
    a = ap.parse_args()
    # Absolute: POV-Ray runs in the .pov file's temporary folder, where a relative +O path lands.
    a.out = os.path.abspath(a.out)
    try:
        spps = sorted(set(int(s) for s in a.spp.split(",")))
    except ValueError:
        ap.error("--spp takes comma-separated integers, e.g. 1,4,16")
    if a.height < 1 or a.reps < 1 or a.rounds < 1 or spps[0] < 1:
        ap.error("--height, --reps, --rounds and every --spp must be at least 1")
    if a.self_check:
        sys.exit(self_check(a))
    stems = [os.path.splitext(os.path.basename(p))[0] for p in a.scenes]
    if len(set(stems)) != len(stems):
        ap.error("two scenes share a file stem, and so an output folder: %s" % " ".join(stems))
    print("# accuracy_peers: height %d, spp %s, %d rounds x %d reps, interleaved; kit %s" % (
        a.height, ",".join(map(str, spps)), a.rounds, a.reps, KIT))
    print("start: " + uptime(), flush=True)
    if compiling():
        say_err("a compile (rustc/cc1) is running: the times are disturbed")
    pov_version = None
    try:
        out = subprocess.run(["povray", "--version"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout
        pov_version = ([l.strip() for l in out.splitlines() if l.startswith("POV-Ray")] or ["POV-Ray ?"])[0]
    except OSError:
        say_err("povray is not on PATH: no POV-Ray rows")
    summaries, ok = [], True
    with tempfile.TemporaryDirectory(prefix="accuracy_peers_") as work:
        for path in a.scenes:
            try:
                s, good = run_scene(path, a, spps, pov_version, work)
            except (OSError, ValueError, KeyError, TypeError, wt.tomllib.TOMLDecodeError) as e:
                s, good = "SUMMARY accuracy_peers %s: error %s: %s" % (os.path.basename(path), type(e).__name__, e), True
                say_err(s)
            summaries.append(s)
            ok &= good
    if compiling():  # the wrapper waits only before the start; one may begin during the run
        say_err("a compile (rustc/cc1) was running at the end: the times may be disturbed")
    print("end: " + uptime())
    for s in summaries:
        print(s)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--mitsuba-worker":
        mitsuba_worker(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), [int(s) for s in sys.argv[5].split(",")],
                       sys.argv[6])
    else:
        main()
