#!/usr/bin/env python3
"""Landmarks for the Lee Perry-Smith scan as points3d (assets/real/lee-perry-smith.landmarks.json).

The six landmarks were read off an orthographic frontal view of ../shared/data/lee-perry-smith/head.obj (its face
looks toward +Z) as world (x, y) positions: the ends of the closed eye slits and the mouth corners
(docs/images/lee-perry-smith-landmarks.png). This casts a ray along -Z through each and writes the first surface hit
as points3d. Needs numpy:  python3 scripts/lee_perry_smith_landmarks.py
"""
import json, os
import numpy as np
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
V=[];F=[]
for line in open(os.path.join(ROOT, '../shared/data/lee-perry-smith/head.obj')):
    if line.startswith('v '): V.append([float(x) for x in line.split()[1:4]])
    elif line.startswith('f '):
        idx=[int(t.split('/')[0])-1 for t in line.split()[1:]]
        for k in range(1,len(idx)-1): F.append([idx[0],idx[k],idx[k+1]])
V=np.array(V);F=np.array(F)
A,B,C=V[F[:,0]],V[F[:,1]],V[F[:,2]]
def hit(x,y):
    o=np.array([x,y,10.0]); d=np.array([0,0,-1.0])
    e1=B-A;e2=C-A; p=np.cross(d,e2); det=(e1*p).sum(1)
    ok=np.abs(det)>1e-12; inv=np.where(ok,1/np.where(ok,det,1),0)
    s=o-A; u=(s*p).sum(1)*inv; q=np.cross(s,e1); v=(q*d).sum(1)*inv; t=(e2*q).sum(1)*inv
    m=ok&(u>=0)&(v>=0)&(u+v<=1)&(t>0)
    t=np.where(m,t,np.inf); i=np.argmin(t)
    return (o+t[i]*d).tolist()
pts={"right_eye_outer":(-1.025,1.64),"right_eye_inner":(-0.40,1.7125),"left_eye_inner":(0.1875,1.7125),
     "left_eye_outer":(0.844,1.65),"mouth_right":(-0.5125,0.41),"mouth_left":(0.3375,0.425)}
out={"format":"facefit-landmarks/1","points3d":{k:[round(c,4) for c in hit(*v)] for k,v in pts.items()}}
print(json.dumps(out,indent=1))
json.dump(out,open(os.path.join(ROOT, 'assets/real/lee-perry-smith.landmarks.json'),'w'),indent=2)
