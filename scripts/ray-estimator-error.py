#!/usr/bin/env python3
"""What shadow rays alone would need: the error of a pure ray-cast form-factor estimate.

Two parallel squares (Howell C-11), unoccluded. The estimate is the area-to-area
Monte Carlo form factor that a rays-only loop computes -- the point kernel
cos cos / (pi r^2) averaged over N ray ends, stratified on both squares (jittered
sqrt(N) x sqrt(N) grids, the pairing of the two grids' cells shuffled, as the ray ends of
patch_row are) -- against the closed form; rms relative error over 20 trials.
Used in docs/performance.md ("Form factors: speed"). Pure Python, ~1 minute:
    python3 scripts/ray-estimator-error.py
"""
import math, random
# Howell C-11: parallel unit squares at distance c=1: exact F
def c11(a,b,c):
    X=a/c; Y=b/c
    return 2/(math.pi*X*Y)*(math.log(math.sqrt((1+X*X)*(1+Y*Y)/(1+X*X+Y*Y))) + X*math.sqrt(1+Y*Y)*math.atan(X/math.sqrt(1+Y*Y)) + Y*math.sqrt(1+X*X)*math.atan(Y/math.sqrt(1+X*X)) - X*math.atan(X) - Y*math.atan(Y))
for (s,d) in [(1,1),(0.1,1)]:
  exact = c11(s,s,d)
  random.seed(1)
  for n in [16,256,4096,65536]:
    g=int(math.sqrt(n)); errs=[]
    for trial in range(20):
        tot=0
        perm=list(range(g*g)); random.shuffle(perm)
        for k in range(g*g):
            i,j=divmod(k,g); p,q=divmod(perm[k],g)
            x1=(i+random.random())/g*s; y1=(j+random.random())/g*s
            x2=(p+random.random())/g*s; y2=(q+random.random())/g*s
            r2=(x1-x2)**2+(y1-y2)**2+d*d
            tot+= d*d/(math.pi*r2*r2)
        F=tot/(g*g)*s*s
        errs.append(((F-exact)/exact)**2)
    print(f"size {s} dist {d}: exact {exact:.6f} n={n:6d} rms rel err {math.sqrt(sum(errs)/len(errs)):.2e}")
