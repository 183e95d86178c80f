// The body viewer's plain math (ui/app/viewer/front_projection.js), without a browser.
import { test } from 'node:test';
import assert from 'node:assert/strict';

import {
  MM_PER_M, VIEW_DIRECTIONS, boxToMm, cssToNdc, extentAt, frameExtent, frontPointsMm, ndcToCss,
  usedVertices, viewExtent,
} from '../../app/viewer/front_projection.js';

const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
const near = (actual, expected, eps = 1e-9) =>
  assert.ok(Math.abs(actual - expected) <= eps, `${actual} is not ${expected} ±${eps}`);

test('views put the camera in front (+Z), at the subject\'s left (+X) and behind (-Z)', () => {
  assert.deepEqual(VIEW_DIRECTIONS.front, [0, 0, 1]);
  assert.deepEqual(VIEW_DIRECTIONS.side, [1, 0, 0]);
  assert.deepEqual(VIEW_DIRECTIONS.back, [0, 0, -1]);
});

test('the side view sees the depth across the screen, front and back the width', () => {
  const size = [0.6, 1.8, 0.3];
  assert.deepEqual(viewExtent(size, 'front'), { width: 0.6, height: 1.8 });
  assert.deepEqual(viewExtent(size, 'back'), { width: 0.6, height: 1.8 });
  assert.deepEqual(viewExtent(size, 'side'), { width: 0.3, height: 1.8 });
  assert.throws(() => viewExtent(size, 'top'), /unknown view 'top'/);
});

test('a tall body in a portrait canvas is framed by its height, with the margin free', () => {
  const { halfWidth, halfHeight } = frameExtent(0.6, 1.8, 600 / 800, 0.05);
  near(halfHeight, 0.9 / 0.9);
  near(halfWidth, halfHeight * 0.75);
  near(0.9 / halfHeight, 0.9);  // the body fills 90 % of the height: 5 % free above and below
});

test('a wide body in a narrow canvas is framed by its width', () => {
  const { halfWidth, halfHeight } = frameExtent(1.8, 1.8, 0.5, 0);  // arms out, aspect 1:2
  near(halfWidth, 0.9);
  near(halfHeight, 1.8);
});

test('NDC and CSS pixels convert both ways, y down on the screen', () => {
  assert.deepEqual(ndcToCss(-1, 1, 600, 800), [0, 0]);
  assert.deepEqual(ndcToCss(1, -1, 600, 800), [600, 800]);
  assert.deepEqual(ndcToCss(0, 0, 600, 800), [300, 400]);
  for (const [px, py] of [[0, 0], [17.25, 640.5], [600, 800]]) {
    const [nx, ny] = cssToNdc(px, py, 600, 800);
    const [bx, by] = ndcToCss(nx, ny, 600, 800);
    near(bx, px, 1e-9);
    near(by, py, 1e-9);
  }
});

test('used vertices are those an index names, each once, in order', () => {
  assert.deepEqual([...usedVertices(new Uint32Array([5, 2, 7, 7, 2, 9]), 12)], [2, 5, 7, 9]);
  assert.deepEqual([...usedVertices(null, 4)], [0, 1, 2, 3]);
  assert.deepEqual([...usedVertices(new Uint16Array([]), 3)], []);
});

test('front points are x, y in mm, after the node\'s matrix', () => {
  const positions = new Float32Array([0.1, 1.0, 0.2, -0.25, 0.5, 0, 9, 9, 9]);
  assert.deepEqual([...frontPointsMm(positions, new Uint32Array([0, 1]), IDENTITY)].map(Math.round), [100, 1000, -250, 500]);
  // A node moved 0.05 m up and 0.01 m right (column-major: translation in elements 12..14).
  const moved = [...IDENTITY];
  moved[12] = 0.01;
  moved[13] = 0.05;
  const [x, y] = frontPointsMm(positions, new Uint32Array([1]), moved);
  near(x, -240, 1e-3);
  near(y, 550, 1e-3);
  assert.equal(MM_PER_M, 1000);
});

test('the extent at a height takes the points within the band, or null', () => {
  // An arm-like ring at y = 1200 mm from x = 180 to 260, and stray points out of the band.
  const points = new Float32Array([180, 1190, 260, 1214, 220, 1205, 500, 1216, -50, 1184, 300, 1400]);
  assert.deepEqual(extentAt(points, 1200, 15), [180, 260]);
  assert.deepEqual(extentAt(points, 1200, 20), [-50, 500]);
  assert.equal(extentAt(points, 800, 15), null);
  assert.equal(extentAt(new Float32Array(0), 1200), null);
});

test('a box in metres becomes millimetres', () => {
  assert.deepEqual(boxToMm({ min: [-0.3, 0, -0.15], max: [0.3, 1.8, 0.15] }).max.map(Math.round), [300, 1800, 150]);
});
