# unaligned.py LOG.jsonl TRAJECTORY.tum: the mean and largest distance of the
# trajectory to the log's truth records at the same times (1 ms), in the map
# frame, with no alignment, and the mean heading error (rad).
import json,sys,math
def truth(log):
  T={}
  for line in open(log):
    if '"type":"truth"' in line:
      j=json.loads(line); p=j['T_map_base']; T[round(j['t'],3)]=(p['x_m'],p['y_m'],p['theta_rad'])
  return T
def tum(f):
  out=[]
  for line in open(f):
    if line.startswith('#') or not line.strip(): continue
    v=list(map(float,line.split())); th=2*math.atan2(v[6],v[7]); out.append((round(v[0],3),v[1],v[2],th))
  return out
def err(log,traj):
  T=truth(log); e=[];h=[]
  for t,x,y,th in tum(traj):
    if t in T:
      a=T[t]; e.append(math.hypot(x-a[0],y-a[1])); d=th-a[2]; h.append(abs(math.atan2(math.sin(d),math.cos(d))))
  return sum(e)/len(e), max(e), sum(h)/len(h)
if __name__=='__main__':
  print("%.4f %.4f %.4f"%err(sys.argv[1],sys.argv[2]))
