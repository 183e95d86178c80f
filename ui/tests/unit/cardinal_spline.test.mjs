import {test} from 'node:test';
import assert from 'node:assert/strict';
import {sampleSpline, splinePoint} from '../../app/sketch/cardinal_spline.js';

test('the spline passes through every control point', () => {
  const controls = [[0, 0], [40, 10], [80, -5], [120, 30]];
  for (let i = 0; i + 1 < controls.length; ++i) {
    assert.deepEqual(splinePoint(controls, 0.5, i, 0).map((v) => +v.toFixed(9)), controls[i]);
    assert.deepEqual(splinePoint(controls, 0.5, i, 1).map((v) => +v.toFixed(9)), controls[i + 1]);
  }
});

test('collinear evenly spaced controls give the straight line, evenly', () => {
  const controls = [[0, 0], [40, 0], [80, 0]];
  const [x, y] = splinePoint(controls, 0.5, 0, 0.5);
  assert.ok(Math.abs(x - 20) < 1e-9 && Math.abs(y) < 1e-9);
});

test('a sampled curve holds the controls and no step is longer than asked', () => {
  const controls = [[0, 0], [40, 10], [80, -5], [120, 30]];
  const line = sampleSpline(controls, 0.5, 5);
  for (const c of controls) assert.ok(line.some((p) => Math.hypot(p[0] - c[0], p[1] - c[1]) < 1e-9));
  for (let i = 1; i < line.length; ++i) assert.ok(Math.hypot(line[i][0] - line[i - 1][0], line[i][1] - line[i - 1][1]) < 7);
});

test('moving one control changes only the four segments around it', () => {
  const controls = Array.from({length: 9}, (_, i) => [i * 40, Math.sin(i) * 20]);
  const moved = controls.map((p) => p.slice());
  moved[4] = [160, 90];
  for (let seg = 0; seg + 1 < controls.length; ++seg) {
    const a = splinePoint(controls, 0.5, seg, 0.5), b = splinePoint(moved, 0.5, seg, 0.5);
    const changed = Math.hypot(a[0] - b[0], a[1] - b[1]) > 1e-9;
    assert.equal(changed, seg >= 2 && seg <= 5, `segment ${seg}`);
  }
});
