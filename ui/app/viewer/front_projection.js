// The plain math behind the body viewer, kept free of three.js and the DOM so that node can test it.
// Units: the glb files are in metres (glTF); the product, and the front-view plane the sketch strokes
// live in, are in millimetres: (x, y) = (X·1000, Y·1000), x to the viewer's right, y up.

export const MM_PER_M = 1000;

// Where each named view puts the camera, as a unit direction from the body's centre. The subject
// faces +Z; 'side' is the subject's left side, which is +X.
export const VIEW_DIRECTIONS = Object.freeze({
  front: Object.freeze([0, 0, 1]),
  side: Object.freeze([1, 0, 0]),
  back: Object.freeze([0, 0, -1]),
});

// The width and height (metres) that a view of a box of `size` [x, y, z] sees: the side view sees
// the box's depth across the screen.
export function viewExtent(size, view) {
  if (!(view in VIEW_DIRECTIONS)) throw new Error(`unknown view '${view}'`);
  return { width: view === 'side' ? size[2] : size[0], height: size[1] };
}

// The half-sizes of an orthographic frustum that shows a width × height rectangle whole, centred,
// in a viewport of the given aspect (width / height), with `margin` (a fraction of the visible
// height and width) left free on each side.
export function frameExtent(width, height, aspect, margin = 0.05) {
  const fill = 1 - 2 * margin;
  const halfHeight = Math.max(height / 2, width / 2 / aspect) / fill;
  return { halfWidth: halfHeight * aspect, halfHeight };
}

// Normalised device coordinates (-1..1, y up) <-> CSS pixels from the canvas's top-left (y down).
export function ndcToCss(ndcX, ndcY, width, height) {
  return [(ndcX + 1) / 2 * width, (1 - ndcY) / 2 * height];
}

export function cssToNdc(px, py, width, height) {
  return [px / width * 2 - 1, 1 - py / height * 2];
}

// The vertices that an index list uses, each once, in increasing order; all `vertexCount` of them
// when there is no index. A primitive of a glb may share its vertex arrays with the others (the
// station's body does), so "the part's vertices" are the ones its triangles use.
export function usedVertices(index, vertexCount) {
  if (!index) return Uint32Array.from({ length: vertexCount }, (_, i) => i);
  const used = new Uint8Array(vertexCount);
  for (let i = 0; i < index.length; i++) used[index[i]] = 1;
  const out = new Uint32Array(used.reduce((n, u) => n + u, 0));
  for (let v = 0, n = 0; v < vertexCount; v++) if (used[v]) out[n++] = v;
  return out;
}

// The chosen vertices of `positions` (x, y, z triples, metres), placed by `matrix` (16 numbers,
// column-major, as three.js's Matrix4.elements), as front-view (x, y) pairs in millimetres.
export function frontPointsMm(positions, vertices, matrix) {
  const m = matrix;
  const out = new Float32Array(vertices.length * 2);
  for (let i = 0; i < vertices.length; i++) {
    const p = vertices[i] * 3;
    const x = positions[p], y = positions[p + 1], z = positions[p + 2];
    out[2 * i] = (m[0] * x + m[4] * y + m[8] * z + m[12]) * MM_PER_M;
    out[2 * i + 1] = (m[1] * x + m[5] * y + m[9] * z + m[13]) * MM_PER_M;
  }
  return out;
}

// [xmin, xmax] (mm) of the (x, y) pairs whose y lies within ±tolerance of yMm, or null if none does.
export function extentAt(pointsMm, yMm, tolerance = 15) {
  let min = Infinity, max = -Infinity;
  for (let i = 0; i < pointsMm.length; i += 2) {
    if (Math.abs(pointsMm[i + 1] - yMm) > tolerance) continue;
    const x = pointsMm[i];
    if (x < min) min = x;
    if (x > max) max = x;
  }
  return min <= max ? [min, max] : null;
}

// A box {min: [x, y, z], max: [x, y, z]} in metres, in millimetres.
export function boxToMm(box) {
  return { min: box.min.map((v) => v * MM_PER_M), max: box.max.map((v) => v * MM_PER_M) };
}
