// Cardinal splines as the daemon fits them (core/garment/cardinal_spline.hpp, thesis eq. 6-1 and
// 6-2), to draw a sketched garment's fitted outline: segment i runs from control P_i to P_(i+1)
// with tangents s (P_(i+1) - P_(i-1)) and s (P_(i+2) - P_i), s = (1 - tension) / 2; past the ends,
// phantom controls reflected through the end ones stand in. Points are [x, y].

function control(controls, i) {
  const n = controls.length;
  if (i < 0) return [2 * controls[0][0] - controls[1][0], 2 * controls[0][1] - controls[1][1]];
  if (i >= n) return [2 * controls[n - 1][0] - controls[n - 2][0], 2 * controls[n - 1][1] - controls[n - 2][1]];
  return controls[i];
}

// The point at t in [0, 1] of segment `segment` (a cubic Hermite segment with cardinal tangents).
export function splinePoint(controls, tension, segment, t) {
  const s = (1 - tension) / 2;
  const [p0, p1, p2, p3] = [-1, 0, 1, 2].map((k) => control(controls, segment + k));
  const t2 = t * t, t3 = t2 * t;
  const h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  return [0, 1].map((c) => h00 * p1[c] + h10 * s * (p2[c] - p0[c]) + h01 * p2[c] + h11 * s * (p3[c] - p1[c]));
}

// The curve as a polyline through every control, with points at most stepMm apart between them.
export function sampleSpline(controls, tension, stepMm) {
  if (controls.length < 2) return controls.slice();
  const line = [controls[0]];
  for (let i = 0; i + 1 < controls.length; ++i) {
    const chord = Math.hypot(controls[i + 1][0] - controls[i][0], controls[i + 1][1] - controls[i][1]);
    const steps = Math.max(1, Math.ceil(chord / stepMm));
    for (let k = 1; k <= steps; ++k) line.push(splinePoint(controls, tension, i, k / steps));
  }
  return line;
}
