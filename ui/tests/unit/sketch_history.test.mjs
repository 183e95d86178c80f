import {test} from 'node:test';
import assert from 'node:assert/strict';
import {SketchHistory} from '../../app/sketch/sketch_history.js';

const stroke = (n) => ({kind: 'stroke', stroke: {points: [[n, 0], [n, 100]]}});
const move = (point) => ({kind: 'move', curve: {segment: 'trunk', role: 'low_side'}, point, from: [0, 0], to: [10, 0]});

test('undo and redo walk the actions back and forth; a new action ends the redo', () => {
  const h = new SketchHistory();
  assert.equal(h.undo(), null);
  h.push(stroke(1));
  h.push(stroke(2));
  h.push(move(3));
  assert.equal(h.strokes().length, 2);
  assert.equal(h.undo().kind, 'move');
  assert.equal(h.moves().length, 0);
  assert.ok(h.canRedo);
  assert.equal(h.redo().kind, 'move');
  h.undo();
  h.push(stroke(3));
  assert.ok(!h.canRedo);
  assert.deepEqual(h.strokes().map((s) => s.points[0][0]), [1, 2, 3]);
});

test('clear forgets everything', () => {
  const h = new SketchHistory();
  h.push(stroke(1));
  h.undo();
  h.clear();
  assert.ok(!h.canUndo && !h.canRedo);
});
