#!/usr/bin/env python3
# Independent reference for V1 (mav_open_loop) and V2 (mav_two_stage_gravity_turn), docs/verification.md §3.
#
# What it is: a pure-Python re-implementation of the MAV ascent model, written from
# the published model description (docs/model.md §3-§5, §9: constants, fit coefficients, C_D) ONLY. It imports
# nothing from trajopt and reads no trajopt file (no scenario, no config, no output): every
# constant below is typed in from that description. It was first written by an auditor (fixed-step
# RK4 that stepped straight across the model's kinks, evaluating the sections from the state at
# every RHS call); this copy keeps that physics unchanged and adds its own event location
# (bisection on a re-taken RK4 step) so the sections are frozen within a step and switched exactly
# on the switching surfaces, as docs/model.md §8 asks — this makes the reference converge at 4th order
# instead of O(h) (a jump in T, hence in Mach and C_D, stepped across costs O(h) per crossing).
#   --no-events reproduces the auditor's original stepping (sections from the state at every call);
#   --no-kahan drops the compensated summation of the state (see COMP below).
#
# Model: point-mass Mars gravity mu = 4.2828314e13, R = 3396 km, rotation 7.088e-5 rad/s about +z
# (inertial frame = planet-fixed frame at t = 0); Mars-GRAM 2005 fit (T in 5 sections, ln rho a
# 10th-order polynomial, h in km), above 320 km rho(320)*exp(-(h-320)/25 km), T = 136.5 K;
# a = sqrt(1.35 * 8.3144598/0.04334 * T); Mach = |V - Omega x r| / a; C_D piecewise linear through
# (0.5,0.2) (1,0.4) (1.3,0.57) (2.5,0.4) (4,0.3); S = 0.091 m^2; thrust direction from elevation /
# azimuth in the local north-east-up frame, vertical, or along V_G; mdot = -T/(g0 Isp).
#
# The state sums use Kahan compensation: plain summation of ~1e5 RK4 increments left a rounding
# error of ~1e-10 kg in the mass (hence in T/m) worth ~1e-6 m on V2 that grew as h shrank.
#
# Run:   python3 tests/reference/independent_ascent.py v1 0.005      (~1 s)
#        python3 tests/reference/independent_ascent.py v2 0.005      (~7 s)
# (argument 2: RK4 step [s]; run at two step sizes, e.g. 0.01 and 0.005, to see its own error.)
# tests/verification/ascent_verification_test.cpp (MatchesTheIndependentPythonReference) holds its
# h = 0.005 s output. Measured step-size changes 0.01 -> 0.005 s: V1 1.9e-9 m, 1.2e-12 m/s;
# V2 4.5e-9 m, 1.1e-11 m/s; event times <= 3e-12 s (0.02 -> 0.01 s even smaller: rounding floor).
# Output: line 1 the final state x y z [m] vx vy vz [m/s] m [kg] at the end time (60 s / 600 s);
#         line 2 final altitude, periapsis and apoapsis altitudes [km]; then one line per
#         located state event: t [s], kind, boundary, altitude [m], Mach.
import math, sys
mu=4.2828314e13; R=3396.0e3; W=7.088e-5; g0=9.80665
gam=1.35; Rs=8.3144598/0.04334
TB=[5.04,35.53,75.07,170.05]
TC=[[1.941652034325321e2,3.415126502921027],
    [2.220519114287426e2,-2.129543575042308,5.776725906697e-3],
    [-1.166700024356974e4,1.407033824881397e3,-68.293490289773885,1.732604336852450,-2.4282109172326e-2,1.785414835183911e-4,-5.388211105876920e-7],
    [2.235938205082397e5,-1.522453634203182e4,4.473778178802255e2,-7.404992496139436,7.5523662530184e-2,-4.862260819979541e-4,1.930903736685301e-6,-4.327597099336157e-9,4.194150230099975e-12],
    [136.5]]
P=[-4.172119763435839,-0.096179484326282,1.413771036602e-3,-9.603504536940288e-5,2.272923177465556e-6,-2.883775814622154e-8,2.145912177247706e-10,-9.620258504409526e-13,2.558809216119519e-15,-3.724118893425651e-18,2.287447109373264e-21]
def poly(c,x):
    return sum(ci*x**i for i,ci in enumerate(c))
lnr320=poly(P,320.0)
HB=[b*1e3 for b in TB]+[320.0e3]          # altitude-section boundaries [m]; section 5 = above 320 km
def alt_section(hm):
    return sum(1 for b in HB if hm>=b)
def atm(hm,s=None):
    # s: frozen altitude section (0..5); None = from the state (the auditor's original rule)
    hk=hm/1000.0
    if s is None: s=alt_section(hm)
    if s>=5: return math.exp(lnr320-(hk-320.0)/25.0),136.5
    return math.exp(poly(P,hk)),poly(TC[min(s,4)],hk)
CDM=[0.5,1.0,1.3,2.5,4.0]; CDV=[0.2,0.4,0.57,0.4,0.3]
def cd_segment(M):
    return sum(1 for k in CDM if M>=k)
def cd(M,seg=None):
    if seg is None: seg=cd_segment(M)
    if seg<=0: return CDV[0]
    if seg>=5: return CDV[-1]
    i=seg
    return CDV[i-1]+(CDV[i]-CDV[i-1])*(M-CDM[i-1])/(CDM[i]-CDM[i-1])
S=0.091
MODE=[None,None]   # [altitude section, C_D segment] frozen within a step; None = from the state
def ground(x):
    rx,ry,rz,vx,vy,vz,m=x
    return vx+W*ry, vy-W*rx, vz
def mach(x,s):
    r=math.sqrt(x[0]**2+x[1]**2+x[2]**2)
    gx,gy,gz=ground(x)
    _,T=atm(r-R,s)
    return math.sqrt(gx*gx+gy*gy+gz*gz)/math.sqrt(gam*Rs*T)
def rhs(t,x,law):
    rx,ry,rz,vx,vy,vz,m=x
    r=math.sqrt(rx*rx+ry*ry+rz*rz)
    ax=-mu*rx/r**3; ay=-mu*ry/r**3; az=-mu*rz/r**3
    gx=vx+W*ry; gy=vy-W*rx; gz=vz
    V=math.sqrt(gx*gx+gy*gy+gz*gz)
    rho,T=atm(r-R,MODE[0])
    a=math.sqrt(gam*Rs*T)
    k=-0.5*rho*V*cd(V/a,MODE[1])*S/m
    ax+=k*gx; ay+=k*gy; az+=k*gz
    mdot=0.0
    th=law(t)
    if th is not None:
        Tn,kind,val=th
        ux,uy,uz=rx/r,ry/r,rz/r
        if kind=='vert': d=(ux,uy,uz)
        elif kind=='ang':
            el,az_=val
            rho_=math.hypot(rx,ry); ex,ey,ez=-ry/rho_,rx/rho_,0.0
            nx=uy*ez-uz*ey; ny=uz*ex-ux*ez; nz=ux*ey-uy*ex
            ce=math.cos(el)
            d=(ce*math.cos(az_)*nx+ce*math.sin(az_)*ex+math.sin(el)*ux,
               ce*math.cos(az_)*ny+ce*math.sin(az_)*ey+math.sin(el)*uy,
               ce*math.cos(az_)*nz+ce*math.sin(az_)*ez+math.sin(el)*uz)
        else: d=(gx/V,gy/V,gz/V)
        ax+=Tn/m*d[0]; ay+=Tn/m*d[1]; az+=Tn/m*d[2]
        mdot=-Tn/(g0*328.6)
    return [vx,vy,vz,ax,ay,az,mdot]
def rk4_inc(x,t,h,law):
    k1=rhs(t,x,law); x2=[a+0.5*h*b for a,b in zip(x,k1)]
    k2=rhs(t+0.5*h,x2,law); x3=[a+0.5*h*b for a,b in zip(x,k2)]
    k3=rhs(t+0.5*h,x3,law); x4=[a+h*b for a,b in zip(x,k3)]
    k4=rhs(t+h,x4,law)
    return [h/6*(b+2*c+2*d+e) for b,c,d,e in zip(k1,k2,k3,k4)]
def rk4_step(x,t,h,law):
    return [a+b for a,b in zip(x,rk4_inc(x,t,h,law))]
COMP=[0.0]*7   # Kahan compensation of the state sums: without it the rounding of ~1e5 additions
               # (mass especially: 1e-10 kg, hence thrust acceleration) costs ~1e-6 m on V2
def advance(x,inc):
    out=[]
    for i,(a,b) in enumerate(zip(x,inc)):
        y=b-COMP[i]; s_=a+y; COMP[i]=(s_-a)-y; out.append(s_)
    return out
def switches(x):
    # signed switching functions of the frozen mode: (altitude - lower/upper boundary) and
    # (Mach^2 - lower/upper knot^2) with the frozen section's temperature
    s,c=MODE
    h=math.sqrt(x[0]**2+x[1]**2+x[2]**2)-R
    M=mach(x,s)
    g=[]
    if s>0: g.append(('alt',-1,h-HB[s-1]))
    if s<5: g.append(('alt',+1,h-HB[s]))
    if c>0: g.append(('mach',-1,M*M-CDM[c-1]**2))
    if c<5: g.append(('mach',+1,M*M-CDM[c]**2))
    return g
EVENTS=[]
def crossed(x0,x1):
    g0s=switches(x0); g1s=switches(x1)
    for (kind,d,a),(_,_,b) in zip(g0s,g1s):
        if (d>0 and a<0 and b>=0) or (d<0 and a>0 and b<=0): return True
    return False
def apply_event(t,x):
    for kind,d,g in switches(x):
        if (d>0 and g>=0) or (d<0 and g<=0):
            if kind=='alt':
                b=HB[MODE[0]] if d>0 else HB[MODE[0]-1]
                MODE[0]+=d
                MODE[1]=cd_segment(mach(x,MODE[0]))   # T jumps: re-evaluate Mach, then C_D
                EVENTS.append((t,'altitude_section',b,math.sqrt(sum(v*v for v in x[:3]))-R,mach(x,MODE[0])))
            else:
                b=CDM[MODE[1]] if d>0 else CDM[MODE[1]-1]
                MODE[1]+=d
                EVENTS.append((t,'mach_section',b,math.sqrt(sum(v*v for v in x[:3]))-R,mach(x,MODE[0])))
            return
def rk4(x,t0,t1,dt,law,events):
    n=max(1,round((t1-t0)/dt)); h=(t1-t0)/n
    if events:
        MODE[0]=alt_section(math.sqrt(sum(v*v for v in x[:3]))-R)
        MODE[1]=cd_segment(mach(x,MODE[0]))
    for i in range(n):
        t=t0+i*h; left=h
        while True:
            xn=advance(x,rk4_inc(x,t,left,law)) if KAHAN else rk4_step(x,t,left,law)
            if not events or not crossed(x,xn): break
            lo,hi=0.0,left                      # bisection on the (re-taken) step length
            for _ in range(200):
                mid=0.5*(lo+hi)
                if mid<=lo or mid>=hi: break
                if crossed(x,rk4_step(x,t,mid,law)): hi=mid
                else: lo=mid
            x=advance(x,rk4_inc(x,t,hi,law)) if KAHAN else rk4_step(x,t,hi,law); t+=hi; left-=hi
            apply_event(t,x)
            if left<=1e-12*h: xn=x; break
        x=xn
    return x
d=math.pi/180
lat,lon=21.0*d,74.5*d; rr=R-600.0
r0=[rr*math.cos(lat)*math.cos(lon),rr*math.cos(lat)*math.sin(lon),rr*math.sin(lat)]
x0=r0+[-W*r0[1],W*r0[0],0.0,227.0]
case=sys.argv[1]; dt=float(sys.argv[2]); events='--no-events' not in sys.argv; KAHAN='--no-kahan' not in sys.argv
if not events: MODE[:]=[None,None]
if case=='v1':
    segs=[(0,10,lambda t:(5300,'vert',None)),
          (10,30,lambda t:(5300,'ang',((90-1.5*(t-10))*d,45*d))),
          (30,60,lambda t:(5300,'ang',(60*d,45*d)))]
else:
    segs=[(0,10,lambda t:(5300,'vert',None)),
          (10,70,lambda t:(5300,'ang',((90-1.5*(t-10))*d,45*d))),
          (70,480,lambda t:None),(480,530,lambda t:(2700,'along',None)),(530,600,lambda t:None)]
x=x0
for a,b,law in segs:
    x=rk4(x,a,b,dt,law,events)
    if case=='v2' and b==70: x=advance(x,[0,0,0,0,0,0,-25.0])
print(' '.join('%.17g'%v for v in x))
r=math.sqrt(sum(v*v for v in x[:3])); v2=sum(v*v for v in x[3:6])
aa=1/(2/r-v2/mu)
hx=x[1]*x[5]-x[2]*x[4]; hy=x[2]*x[3]-x[0]*x[5]; hz=x[0]*x[4]-x[1]*x[3]
e=math.sqrt(max(0,1-(hx*hx+hy*hy+hz*hz)/(mu*aa)))
print('alt_km',(r-R)/1e3,'peri_km',(aa*(1-e)-R)/1e3,'apo_km',(aa*(1+e)-R)/1e3)
for ev in EVENTS: print('event %.15g %s boundary=%.15g h_m=%.12g mach=%.15g'%ev)
