#!/usr/bin/env python3
"""Start-up time of the radiosity CLI (issue 14: under 50 ms): the median wall time of 20
runs each of `--help`, a bake of a 2-polygon scene, `export` and `viewfactors` of it (and
`render`, which also opens the image module, for comparison), with the shared libraries
each loads.

usage: bench/startup.py [path/to/radiosity] [--runs N]
Exit status 1 when a target command's median is over 50 ms.
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

TARGET_MS = 50.0


def main():
    args = [a for a in sys.argv[1:]]
    runs = 20
    if "--runs" in args:
        i = args.index("--runs")
        runs = int(args[i + 1])
        del args[i:i + 2]
    here = os.path.dirname(os.path.abspath(__file__))
    binary = args[0] if args else os.path.join(here, "..", "build", "release", "apps", "radiosity", "radiosity")
    binary = os.path.abspath(binary)
    d = tempfile.mkdtemp(prefix="rad_startup_")
    # Two facing unit squares 1 m apart, one of them a lamp: the smallest useful scene.
    with open(os.path.join(d, "two.obj"), "w") as f:
        f.write("mtllib two.mtl\n"
                "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0 1 0\nv 0 1 1\nv 1 1 1\nv 1 1 0\n"
                "o floor\nusemtl grey\nf 1 4 3 2\no lamp\nusemtl lamp\nf 5 8 7 6\n")
    with open(os.path.join(d, "two.mtl"), "w") as f:
        f.write("newmtl grey\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\n")
    vtp = os.path.join(d, "two.vtp")
    commands = [
        ("--help", [binary, "--help"], True),
        ("bake (2 polygons)", [binary, "bake", os.path.join(d, "two.obj"), "-o", vtp, "-q"], True),
        ("export .ply", [binary, "export", vtp, "-o", os.path.join(d, "two.ply")], True),
        ("export .glb", [binary, "export", vtp, "-o", os.path.join(d, "two.glb")], True),
        ("viewfactors", [binary, "viewfactors", os.path.join(d, "two.obj"), "-o", os.path.join(d, "f.csv"), "-q"], True),
        ("render .png (opens the image module)", [binary, "render", vtp, "-o", os.path.join(d, "two.png"),
                                                  "--width", "64", "--height", "64"], False),
    ]
    libs = subprocess.run(["ldd", binary], capture_output=True, text=True).stdout.count("=>")
    print(f"radiosity start-up, median of {runs} runs ({binary}; {libs} shared libraries linked; "
          f"nproc {os.cpu_count()})")
    failed = False
    for name, cmd, target in commands:
        times = []
        for _ in range(runs):
            t = time.perf_counter()
            r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            times.append((time.perf_counter() - t) * 1000)
            if r.returncode not in (0, 1):
                print(f"  {name}: exit {r.returncode}: {r.stderr.decode()[:300]}")
                return 2
        med = statistics.median(times)
        over = target and med > TARGET_MS
        failed |= over
        print(f"  {name:40s} median {med:7.1f} ms  min {min(times):7.1f}  max {max(times):7.1f}"
              + (f"  (target < {TARGET_MS:.0f} ms: {'OVER' if over else 'ok'})" if target else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
