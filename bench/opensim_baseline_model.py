#!/usr/bin/env python3
"""Time OpenSim 4.6's forward run on any model, the way ../shared/bench/opensim_baseline.py times
arm26 (same clock, same work): model loading and initSystem excluded; state copy,
equilibrateMuscles, Manager set-up and integration to the end time included; RungeKuttaMerson
(OpenSim's default) at the given accuracy, integrated straight to the end (no report stops).
Prints one JSON object per accuracy: {"model", "case", "accuracy", "opensim_wall_s" (median),
"min_s", "runs"}.

Controls are constant and prescribed with a PrescribedController: `--control NAME=VALUE` for
single actuators, `--default-control V` for the rest (default 0). `--lock COORD` locks a
coordinate (repeatable). `--case run_b` is the reference's run b of arm26 and arm26_millard
(r_shoulder_elev locked, triceps 0.05, every other muscle 0.5)."""
import argparse, json, os, statistics, sys, time
import opensim as osim


def build(path, case, locks, controls, default_control):
    osim.Logger.setLevelString('error')
    m = osim.Model(path)
    if case == 'run_b':
        locks = list(locks) + ['r_shoulder_elev']
    for c in locks:
        m.getCoordinateSet().get(c).set_locked(True)
    acts = m.getActuators()
    pc = osim.PrescribedController()
    used = []
    for i in range(acts.getSize()):
        name = acts.get(i).getName()
        if name in controls:
            v = controls[name]
        elif case == 'run_b':
            v = 0.05 if name.startswith('TRI') else 0.5
        else:
            v = default_control
        pc.addActuator(acts.get(i))
        pc.prescribeControlForActuator(name, osim.Constant(v))
        used.append((name, v))
    unknown = set(controls) - {acts.get(i).getName() for i in range(acts.getSize())}
    if unknown:
        sys.exit(f'unknown actuator(s) in --control: {", ".join(sorted(unknown))}')
    m.addController(pc)
    return m, m.initSystem(), used


def run_once(m, s0, accuracy, duration):
    t = time.perf_counter()
    s = osim.State(s0)
    s.setTime(0.0)
    m.equilibrateMuscles(s)
    mgr = osim.Manager(m)
    mgr.setIntegratorAccuracy(accuracy)
    mgr.initialize(s)
    mgr.integrate(duration)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('model', help='.osim file')
    ap.add_argument('--case', default='', help='run_b: the reference run b (arm26 and arm26_millard)')
    ap.add_argument('--lock', action='append', default=[], help='coordinate to lock (repeatable)')
    ap.add_argument('--control', action='append', default=[], help='NAME=VALUE constant control (repeatable)')
    ap.add_argument('--default-control', type=float, default=0.0)
    ap.add_argument('--accuracy', default='1e-5,1e-8')
    ap.add_argument('--duration', type=float, default=1.0)
    ap.add_argument('--runs', type=int, default=5)
    ap.add_argument('--warmup', type=int, default=1)
    ap.add_argument('--write-controls', default='', help='also write the controls as an excitations CSV (time, actuators)')
    a = ap.parse_args()
    controls = {}
    for kv in a.control:
        k, _, v = kv.partition('=')
        controls[k] = float(v)
    m, s0, used = build(a.model, a.case, a.lock, controls, a.default_control)
    if a.write_controls:
        with open(a.write_controls, 'w') as f:
            f.write(','.join(['time'] + [n for n, _ in used]) + '\n')
            f.write(','.join(['0'] + [repr(v) for _, v in used]) + '\n')
    for acc in (float(x) for x in a.accuracy.split(',')):
        for _ in range(a.warmup):
            run_once(m, s0, acc, a.duration)
        walls = [run_once(m, s0, acc, a.duration) for _ in range(a.runs)]
        print(json.dumps({'model': os.path.basename(a.model), 'case': a.case or 'constant_controls', 'accuracy': acc,
                          'opensim_wall_s': statistics.median(walls), 'min_s': min(walls), 'runs': a.runs}),
              flush=True)


if __name__ == '__main__':
    sys.exit(main())
