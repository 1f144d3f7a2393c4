#!/usr/bin/env python3
"""Stationarity of the analysed window in the finished dataset runs: compares the first and
second halves of each run's per-period series (record.series): the phase-mean caged fraction
of the caging periods 60-80 against 90-110, and the single-period δmin of periods 60-89 against
90-119. Usage: scripts/series-stationarity.py  (from the repository root)."""
import json,glob,statistics as st, collections
out=[]
for f in sorted(glob.glob('data/sweeps/vipgran-693/points/[0-9]*.json')):
    d=json.load(open(f)); r=d['record']; s=r.get('series') or []
    if not s: continue
    dm=[p['delta_min'] for p in s if p.get('delta_min') is not None]
    cg=[p['caged_mean'] for p in s if p.get('caged_mean') is not None]
    h=len(dm)//2; hc=len(cg)//2
    c=r['config']
    out.append(dict(i=d['index'], n=c['n_particles'], a=c['amplitude_mm'], th=c['phase_shift_pi'],
      d1=st.mean(dm[:h]), d2=st.mean(dm[h:]), sd=st.pstdev(dm), c1=st.mean(cg[:hc]), c2=st.mean(cg[hc:]), cmax=max(cg), cmin=min(cg),
      phi=r['phi_caged'], ks=r['state_ks'], cage=r['state_caging']))
print(len(out), "runs with series")
big=[o for o in out if abs(o['c2']-o['c1'])>0.02]
print("caged fraction (phase mean) of periods 60-80 vs 90-110 differ by > 0.02:", len(big))
for o in sorted(out, key=lambda o: -abs(o['c2']-o['c1']))[:6]:
    print(f"  point {o['i']:3d} N={o['n']} A={o['a']} θ/π={o['th']}: 60-80 {o['c1']:.3f}, 90-110 {o['c2']:.3f} (periods range {o['cmin']:.3f}-{o['cmax']:.3f}); φcaged {o['phi']:.3f} → {o['cage']}")
sgn=[o for o in out if (o['d1']<0)!=(o['d2']<0)]
print("single-period δmin, mean of periods 60-89 vs 90-119 of opposite sign:", len(sgn), [(o['i'],round(o['d1'],4),round(o['d2'],4),o['ks']) for o in sgn])
print("median |mean(90-119) - mean(60-89)| / SD over periods: %.2f" % st.median(abs(o['d2']-o['d1'])/o['sd'] for o in out if o['sd']>0))
print(collections.Counter((o['ks'],o['cage']) for o in out))
