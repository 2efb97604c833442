#!/usr/bin/env python3
"""Dermis against Blender Cycles 3.4 on one matched scene (bench/cycles/README.md).

Builds both renderers' scenes from scene.SCENE, renders each at several sample counts and
at a high sample count as its own reference (two independent halves, cached by a hash of the
settings), and prints per renderer: CPU seconds per sample, RMSE against its own reference on
the object and over the frame, the per-sample variance those imply (the reference's own
noise, measured from its halves, removed), the CPU time to equal RMSE as a ratio
Dermis / Cycles, and the difference of the two references' means on the object and floor.

    bench/cycles/run.py [--quick] [--variants static,motion] [--spp 16,64,256] [--ref-spp 2048]

Exit status: 0; 1 when a render fails; 2 for bad options or missing tools.
"""
import argparse
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import scene as scn  # noqa: E402

TEST_SEED = 1
REF_SEED = 7919  # independent of the test renders


class BenchError(Exception):
    def __init__(self, msg, code):
        super().__init__(msg)
        self.code = code


def file_hash(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:16]


def relocatable(obj, work):
    """obj with the work folder's absolute path replaced by "<work>" in every string, so that
    cache keys survive a copied or moved --work folder (the assets' contents are hashed
    separately)."""
    prefix = os.path.abspath(work)
    if isinstance(obj, str):
        return obj.replace(prefix, "<work>")
    if isinstance(obj, dict):
        return {k: relocatable(v, work) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [relocatable(v, work) for v in obj]
    return obj


def run_timed(cmd, log_path):
    """Runs cmd; returns (wall seconds, CPU seconds of the process: user + system, all threads)."""
    t0 = time.monotonic()
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        _, status, ru = os.wait4(p.pid, 0)
    wall = time.monotonic() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        with open(log_path) as log:
            tail = "".join(log.readlines()[-15:])
        raise BenchError("render failed (exit %d): %s\n  log %s:\n%s" % (code, " ".join(cmd), log_path, tail), 1)
    return wall, ru.ru_utime + ru.ru_stime


def ensure_blender(path, allow_install):
    exe = shutil.which(path)
    if exe:
        return exe
    if path != "blender" or not allow_install:
        raise BenchError("blender not found (%s); install Debian's package: apt-get install blender" % path, 2)
    if os.geteuid() != 0:
        raise BenchError("blender is not installed and this is not root: run `apt-get install blender` first", 2)
    print("installing Debian's blender package (apt-get install blender) ...", flush=True)
    r = subprocess.run(["apt-get", "install", "-y", "--no-install-recommends", "blender"])
    if r.returncode != 0 or not shutil.which("blender"):
        raise BenchError("apt-get install blender failed", 2)
    return shutil.which("blender")


def blender_version(exe):
    out = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    return out.splitlines()[0].strip() if out else "unknown"


def parse_duration(s):
    """Cycles' human-readable time: [[HH:]MM:]SS.ss -> seconds."""
    secs = 0.0
    for part in s.strip().split(":"):
        secs = secs * 60 + float(part)
    return secs


class Renderers:
    def __init__(self, args, work):
        self.args = args
        self.work = work
        self.blender = ensure_blender(args.blender, not args.no_install)
        self.blender_version = blender_version(self.blender)
        if not self.blender_version.startswith("Blender 3.4"):
            print("warning: %s, the facts matched here are Cycles 3.4's" % self.blender_version, file=sys.stderr)
        self.dermis_hash = file_hash(args.dermis)
        self.script_hash = file_hash(os.path.join(HERE, "blender_scene.py"))

    def dermis(self, shot_path, out_pattern, spp, seed):
        out = out_pattern.replace("####", "0001")
        cmd = [self.args.dermis, "render", shot_path, "-o", out_pattern, "--spp", str(spp), "--seed", str(seed),
               "--threads", str(self.args.threads), "--quiet", "--no-preview"]
        wall, cpu = run_timed(cmd, out + ".log")
        return out, wall, cpu

    def cycles(self, job_path, out, spp, seed):
        cmd = [self.blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
               os.path.join(HERE, "blender_scene.py"), "--", job_path, out, str(spp), str(seed), str(self.args.threads)]
        wall, cpu = run_timed(cmd, out + ".log")
        return out, wall, cpu


def image_stats(args, refs, mask, regions, images):
    cmd = [args.stats, "--ref", refs[0], "--ref2", refs[1], "--mask", mask, "--mask-channel", "albedo.R",
           "--erode", "1"]
    for name, value in regions:
        cmd += ["--region", "%s=%r" % (name, value)]
    r = subprocess.run(cmd + images, capture_output=True, text=True)
    if r.returncode != 0:
        raise BenchError("bench_image_stats failed: %s" % r.stderr.strip(), 1)
    return json.loads(r.stdout)


def slope(xs, ys):
    """Least-squares slope of y against x (CPU seconds per sample, set-up cost removed)."""
    n = len(xs)
    if n == 1:
        return ys[0] / xs[0]
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def noise_fit(spps, mses, ref_noise):
    """The renders' own noise: MSE against the reference less the reference's measured noise
    (ref_noise, the variance of the reference from its two halves). The noise follows a power
    law A n^(2b) (b = -0.5 for plain Monte Carlo; quasi-Monte Carlo can do better on smooth
    integrands), b fitted by least squares in log-log. Returns (noise MSE per spp, b)."""
    corr = [max(m - ref_noise, 1e-30) for m in mses]
    b = float("nan")
    if len(spps) > 1:
        b = slope([math.log(n) for n in spps], [0.5 * math.log(c) for c in corr])
    return corr, b


def spp_for_rmse(spps, rmses, target):
    """Sample count at which the RMSE reaches `target`, interpolated log-log between the
    measured counts (extrapolated along the nearest segment's slope outside them)."""
    pts = sorted(zip(spps, rmses))
    if len(pts) == 1:
        n, r = pts[0]
        return n * (r / target) ** 2  # plain Monte Carlo
    for i in range(len(pts) - 1):
        (n0, r0), (n1, r1) = pts[i], pts[i + 1]
        if r1 <= target or i == len(pts) - 2:
            k = math.log(r1 / r0) / math.log(n1 / n0)
            if k >= 0:
                return float("inf")
            return n0 * math.exp(math.log(target / r0) / k)
    return float("nan")


def parse_setting(text):
    """--dermis-set /json/pointer=JSON -> (pointer, value)."""
    if "=" not in text or not text.startswith("/"):
        raise BenchError("--dermis-set: expected /json/pointer=JSON_VALUE, got \"%s\"" % text, 2)
    pointer, raw = text.split("=", 1)
    try:
        value = json.loads(raw)
    except ValueError:
        value = raw  # a bare word is a string: probe_axes=split
    return pointer, value


def set_pointer(doc, pointer, value):
    """Sets the JSON pointer (RFC 6901) in doc, creating objects along the way."""
    parts = [p.replace("~1", "/").replace("~0", "~") for p in pointer.split("/")[1:]]
    node = doc
    for k in parts[:-1]:
        if isinstance(node, list):
            node = node[int(k)]
        else:
            node = node.setdefault(k, {})
    if isinstance(node, list):
        node[int(parts[-1])] = value
    else:
        node[parts[-1]] = value


def measure_variant(variant, args, R):
    desc = scn.scene_for(variant)
    vdir = os.path.join(R.work, variant)
    shot_path, job_path = scn.write_inputs(R.work, variant)
    shot, job = json.load(open(shot_path)), json.load(open(job_path))
    base_shot = json.loads(json.dumps(shot))
    if args.dermis_set:
        # The changed shot goes to its own file: dermis.json stays the base scene (the input of
        # bench_sss_variance).
        for pointer, value in args.dermis_set:
            set_pointer(shot, pointer, value)
        shot_path = os.path.join(vdir, "dermis_set.json")
        with open(shot_path, "w") as f:
            json.dump(shot, f, indent=1)
    assets = {"cage": file_hash(shot["objects"][0]["mesh"]), "floor": file_hash(shot["objects"][1]["mesh"])}

    refdir = os.path.join(R.work, "refs")
    os.makedirs(refdir, exist_ok=True)
    # Each reference is two independent halves (ref_spp / 2 each, seeds REF_SEED and REF_SEED + 1):
    # their mean is the reference and their difference measures its own noise.
    # "scene": one reference per base scene, shared by builds and --dermis-set options that do not
    # change the estimator's mean (faster iterations; wrong for a change that does).
    half = args.ref_spp // 2
    drefs, crefs = [], []
    for h in (0, 1):
        if args.dermis_ref_key == "binary":
            key = {"renderer": "dermis", "binary": R.dermis_hash, "shot": shot}
        else:
            key = {"renderer": "dermis", "binary": "", "shot": base_shot}
        key.update({"assets": assets, "spp": half, "seed": REF_SEED + h})
        drefs.append(os.path.join(refdir, "dermis_%s_%s.0001.exr" % (variant, scn.settings_hash(relocatable(key, R.work)))))
        ckey = scn.settings_hash(relocatable({"renderer": "cycles", "version": R.blender_version, "script": R.script_hash,
                                              "job": job, "assets": assets, "spp": half, "seed": REF_SEED + h}, R.work))
        crefs.append(os.path.join(refdir, "cycles_%s_%s.exr" % (variant, ckey)))
        if not os.path.exists(drefs[h]):
            print("[%s] Dermis reference, half %d: %d spp (cached as %s) ..." %
                  (variant, h + 1, half, os.path.basename(drefs[h])), flush=True)
            R.dermis(shot_path, drefs[h].replace("0001", "####"), half, REF_SEED + h)
        if not os.path.exists(crefs[h]):
            print("[%s] Cycles reference, half %d: %d spp (cached as %s) ..." %
                  (variant, h + 1, half, os.path.basename(crefs[h])), flush=True)
            R.cycles(job_path, crefs[h], half, REF_SEED + h)

    runs = {"dermis": [], "cycles": []}
    for spp in args.spp:
        print("[%s] %d spp: Dermis ..." % (variant, spp), end="", flush=True)
        out, wall, cpu = R.dermis(shot_path, os.path.join(vdir, "dermis_%d.####.exr" % spp), spp, TEST_SEED)
        runs["dermis"].append({"spp": spp, "path": out, "wall": wall, "cpu": cpu})
        print(" %.1f CPU s; Cycles ..." % cpu, end="", flush=True)
        tkey = scn.settings_hash(relocatable({"renderer": "cycles", "version": R.blender_version, "script": R.script_hash,
                                              "job": job, "assets": assets, "spp": spp, "seed": TEST_SEED}, R.work))
        cached = os.path.join(refdir, "cycles_%s_test_%s.exr" % (variant, tkey))
        if args.reuse_cycles and os.path.exists(cached + ".json"):
            t = json.load(open(cached + ".json"))
            out, wall, cpu = cached, t["wall"], t["cpu"]
            print(" %.1f CPU s (cached)" % cpu, flush=True)
        else:
            out, wall, cpu = R.cycles(job_path, os.path.join(vdir, "cycles_%d.exr" % spp), spp, TEST_SEED)
            shutil.copyfile(out, cached + ".tmp")
            os.replace(cached + ".tmp", cached)
            with open(cached + ".json", "w") as f:
                json.dump({"wall": wall, "cpu": cpu}, f)
            print(" %.1f CPU s" % cpu, flush=True)
        runs["cycles"].append({"spp": spp, "path": out, "wall": wall, "cpu": cpu})

    regions = [("object", desc["head"]["albedo"]), ("floor", desc["floor"]["albedo"])]
    res = {"variant": variant, "ref_spp": args.ref_spp, "refs": {"dermis": drefs, "cycles": crefs}}
    st_c = image_stats(args, crefs, drefs[0], regions, [r["path"] for r in runs["cycles"]])
    st_d = image_stats(args, drefs, drefs[0], regions, [r["path"] for r in runs["dermis"]])
    res["pixels"] = st_c["regions"]
    res["mean_diff"] = {}
    for reg in ("object", "floor"):
        c, d = st_c["ref"]["mean"][reg], st_d["ref"]["mean"][reg]
        res["mean_diff"][reg] = [d[k] / c[k] - 1 if c[k] > 0 else float("nan") for k in range(3)]
    for name, st, rr in (("cycles", st_c, runs["cycles"]), ("dermis", st_d, runs["dermis"])):
        r = {"spp": [x["spp"] for x in rr], "cpu": [x["cpu"] for x in rr], "wall": [x["wall"] for x in rr]}
        r["cpu_per_sample"] = slope(r["spp"], r["cpu"])
        # In-process render time (wall, Cycles' header or Dermis's) x threads, at the largest spp.
        attrs = st["images"][len(rr) - 1]["attrs"]
        t = attrs.get("cycles.ViewLayer.render_time") or attrs.get("dermis:renderSeconds")
        r["render_cpu_per_sample"] = (parse_duration(t) if t else float("nan")) * args.threads / rr[-1]["spp"]
        for reg in ("object", "frame"):
            mses = [sum(st["images"][i]["mse"][reg]) / 3 for i in range(len(rr))]
            corr, expo = noise_fit(r["spp"], mses, sum(st["ref"]["noise"][reg]) / 3)
            r[reg] = {"rmse": [math.sqrt(m) for m in mses], "rmse_corrected": [math.sqrt(c) for c in corr],
                      "sigma2": [c * n for c, n in zip(corr, r["spp"])], "exponent": expo}
        res[name] = r
    c, d = res["cycles"], res["dermis"]
    res["ratio"] = {}
    for reg in ("object", "frame"):
        # Equal RMSE at the RMSE Cycles reaches at the largest spp: how many samples Dermis needs.
        target = c[reg]["rmse_corrected"][-1]
        n_d = spp_for_rmse(d["spp"], d[reg]["rmse_corrected"], target)
        res["ratio"][reg] = {
            "variance": d[reg]["sigma2"][-1] / c[reg]["sigma2"][-1],
            "dermis_spp_at_cycles_rmse": n_d,
            "time_to_equal_rmse": d["cpu_per_sample"] * n_d / (c["cpu_per_sample"] * c["spp"][-1]),
            "time_to_equal_rmse_mc": (d["cpu_per_sample"] * d[reg]["sigma2"][-1]) /
                                     (c["cpu_per_sample"] * c[reg]["sigma2"][-1]),
        }
    return res


def report(res, threads):
    c, d = res["cycles"], res["dermis"]
    w = 38
    print()
    print("== %s: Dermis vs Cycles, %d threads, references %d spp; object %d px, floor %d px, frame %d px" %
          (res["variant"], threads, res["ref_spp"], res["pixels"]["object"], res["pixels"]["floor"],
           res["pixels"]["frame"]))
    print("%-*s %12s %12s %14s" % (w, "", "Cycles", "Dermis", "Dermis/Cycles"))

    def row(label, a, b, fmt="%12.4g", ratio=True):
        print("%-*s %s %s %s" % (w, label, fmt % a, fmt % b, ("%14.3f" % (b / a)) if ratio and a else ""))

    row("CPU s per sample (slope over spp)", c["cpu_per_sample"], d["cpu_per_sample"])
    row("  in-process render time x threads", c["render_cpu_per_sample"], d["render_cpu_per_sample"])
    for reg in ("object", "frame"):
        for i, n in enumerate(c["spp"]):
            row("RMSE %s at %d spp" % (reg, n), c[reg]["rmse"][i], d[reg]["rmse"][i])
    n = c["spp"][-1]
    for reg in ("object", "frame"):
        row("per-sample variance at %d spp, %s" % (n, reg), c[reg]["sigma2"][-1], d[reg]["sigma2"][-1])
    for reg in ("object", "frame"):
        row("fitted RMSE exponent in spp, %s" % reg, c[reg]["exponent"], d[reg]["exponent"], "%12.3f", False)
    for reg in ("object", "frame"):
        q = res["ratio"][reg]
        print("%-*s %12s %12.3f   (Dermis needs %.0f spp for Cycles' %d-spp RMSE; as plain MC: %.3f)" %
              (w, "CPU time to equal RMSE, " + reg, "1", q["time_to_equal_rmse"], q["dermis_spp_at_cycles_rmse"], n,
               q["time_to_equal_rmse_mc"]))
    for reg in ("object", "floor"):
        m = res["mean_diff"][reg]
        print("%-*s %12s   R %+.2f %%, G %+.2f %%, B %+.2f %%" % (w, "mean on the %s vs Cycles ref" % reg, "-",
                                                                   100 * m[0], 100 * m[1], 100 * m[2]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer samples: --spp 8,32 --ref-spp 512")
    ap.add_argument("--variants", default="static,motion", help="comma-separated subset of static,motion")
    ap.add_argument("--spp", default=None, help="comma-separated sample counts (default 16,64,256)")
    ap.add_argument("--ref-spp", type=int, default=None, help="reference sample count (default 2048)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--dermis", default=os.path.join(ROOT, "build", "bin", "dermis"))
    ap.add_argument("--stats", default=os.path.join(ROOT, "build", "bin", "bench_image_stats"))
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--no-install", action="store_true", help="never apt-get install blender")
    ap.add_argument("--work", default=os.path.join(ROOT, "out", "cycles-bench"))
    ap.add_argument("--dermis-ref-key", choices=("binary", "scene"), default="binary",
                    help="re-render the Dermis reference when the binary or the shot changes (default), or share one "
                         "per base scene across builds and --dermis-set options (only for changes that keep the mean)")
    ap.add_argument("--reuse-cycles", action="store_true",
                    help="reuse Cycles' test renders and CPU times of an earlier run with the same settings (Cycles "
                         "does not change between Dermis builds; its timings then come from that run)")
    ap.add_argument("--dermis-set", action="append", default=[], metavar="/POINTER=VALUE",
                    help="change the Dermis shot, e.g. /materials/head/probe_axes=split (repeatable)")
    ap.add_argument("--json", default=None, help="also write the figures as JSON here")
    args = ap.parse_args()
    try:
        args.spp = [int(s) for s in (args.spp or ("8,32" if args.quick else "16,64,256")).split(",")]
        if args.ref_spp is None:
            args.ref_spp = 512 if args.quick else 2048
        if any(s < 1 for s in args.spp) or args.ref_spp <= max(args.spp) or args.ref_spp < 2:
            raise BenchError("--spp values must be >= 1 and below --ref-spp (%d)" % args.ref_spp, 2)
        args.dermis_set = [parse_setting(t) for t in args.dermis_set]
        variants = [v for v in args.variants.split(",") if v]
        for v in variants:
            if v not in scn.VARIANTS:
                raise BenchError("--variants: unknown variant \"%s\" (have %s)" % (v, ", ".join(scn.VARIANTS)), 2)
        steps = scn.SCENE["motion"]["steps"]
        if steps < 3 or (steps - 1) & (steps - 2):
            raise BenchError("scene.SCENE motion steps must be 2^k + 1 (Cycles' motion_steps), got %d" % steps, 2)
        for exe, what in ((args.dermis, "--dermis"), (args.stats, "--stats")):
            if not os.access(exe, os.X_OK):
                raise BenchError("%s: %s is not built; build first: cmake --build build -j2" % (what, exe), 2)
        if args.threads < 1:
            raise BenchError("--threads must be >= 1", 2)
        R = Renderers(args, os.path.abspath(args.work))
        print("%s; Dermis %s; %d threads; spp %s; references %d spp; work folder %s" %
              (R.blender_version, R.dermis_hash, args.threads, ",".join(map(str, args.spp)), args.ref_spp, R.work))
        results, failed = [], []
        for v in variants:
            try:
                results.append(measure_variant(v, args, R))
                report(results[-1], args.threads)
            except BenchError as e:
                if e.code != 1:
                    raise
                print("[%s] %s" % (v, e), file=sys.stderr)
                failed.append(v)
        if args.json:
            with open(args.json + ".tmp", "w") as f:
                json.dump(results, f, indent=1)
            os.replace(args.json + ".tmp", args.json)
        if failed:
            print("bench/cycles/run.py: failed: %s" % ", ".join(failed), file=sys.stderr)
            return 1
        return 0
    except BenchError as e:
        print("bench/cycles/run.py: %s" % e, file=sys.stderr)
        return e.code


if __name__ == "__main__":
    sys.exit(main())
