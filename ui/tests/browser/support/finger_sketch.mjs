// Synthetic finger strokes for a skirt on whatever body the station scanned, as a shop assistant
// draws one: each side in two strokes with a gap between them, a little overshoot at the ends,
// hand-like jitter (seeded, so a failure repeats), and a hem that wobbles. Body millimetres in the
// front view; the test turns them into screen pixels with the app's own viewer.

function random(seed) {
  let s = seed >>> 0;
  return () => ((s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32);
}

function line(from, to, stepMm, jitterMm, next) {
  const length = Math.hypot(to[0] - from[0], to[1] - from[1]);
  const n = Math.max(2, Math.round(length / stepMm));
  return Array.from({length: n + 1}, (_, i) => [
    from[0] + (to[0] - from[0]) * i / n + (next() - 0.5) * 2 * jitterMm,
    from[1] + (to[1] - from[1]) * i / n + (next() - 0.5) * 2 * jitterMm]);
}

// body: {waistY, hipY, hemY, waistHalf, hipHalf, centreX} in mm; flareMm: how far the hem
// stands out past the hips on each side.
export function skirtStrokes(body, {flareMm = 70, seed = 11} = {}) {
  const next = random(seed);
  const {waistY, hipY, hemY, waistHalf, hipHalf, centreX: c} = body;
  const side = (sign) => {
    const waist = [c + sign * (waistHalf + 12), waistY + 6];
    const hip = [c + sign * (hipHalf + 18), hipY];
    const hem = [c + sign * (hipHalf + flareMm), hemY - 8];
    const gap = [hip[0] + sign * 4, hip[1] - 14];
    return [line(waist, hip, 6, 1.5, next), line(gap, hem, 6, 1.5, next)];
  };
  const [leftTop, leftBottom] = side(-1);
  const [rightTop, rightBottom] = side(1);
  const hem = line([c - hipHalf - flareMm - 10, hemY + 4], [c + hipHalf + flareMm + 10, hemY - 4], 8, 2, next);
  return [leftTop, leftBottom, rightTop, rightBottom, hem];
}
