#!/usr/bin/env python3
"""One pixel in Mitsuba (prbvolpath, llvm_ad_mono) for a uwllf scene.json: the multiple-scattering
check of RESULTS.md, set beside `uwllf montecarlo --pixel X,Y`.

    /tmp/mitsuba-venv/bin/python bench/peers/pixel_check.py SCENE.json SPP [X Y]

Renders the film crop of pixel (X, Y) (default 80 60, the centre of 160x120) in 8 independent
repeats of SPP/8 paths and prints the mean, its standard error from the repeats' spread, the
repeats themselves and the render time.
"""
import sys, json, time, math, numpy as np, subprocess; sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parent))
import mitsuba as mi, drjit as dr; mi.set_variant('llvm_ad_mono')
import mitsuba_pool as mp  # noqa: E402
sc=json.load(open(sys.argv[1]))
sd=mp.build_scene(mi, sc, 'llvm_ad_mono')
x, y = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (80, 60)
m=mp.render_mitsuba(mi, dr, sd, int(sys.argv[2]), 8, crop=(x,y,1,1))
v=m['repeats'][:,y,x]
print(f'mitsuba pixel ({x},{y}):', v.mean(), '+-', v.std(ddof=1)/math.sqrt(len(v)), 'repeats', v, 'spp', m['spp_total'], 'time', m['render_s'])
