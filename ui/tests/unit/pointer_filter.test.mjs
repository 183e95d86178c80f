import {test} from 'node:test';
import assert from 'node:assert/strict';
import {PointerFilter, kPalmGraceMs} from '../../app/sketch/pointer_filter.js';

const touch = (pointerId, timeStamp = 0) => ({pointerId, pointerType: 'touch', timeStamp});
const pen = (pointerId, timeStamp = 0) => ({pointerId, pointerType: 'pen', timeStamp});

test('one finger draws; a second finger makes a pinch of both, and neither draws', () => {
  const f = new PointerFilter();
  assert.deepEqual(f.down(touch(1)), {draw: true, cancel: null});
  assert.deepEqual(f.down(touch(2)), {draw: false, cancel: 1});
  assert.ok(!f.owns(1) && !f.owns(2));
  assert.equal(f.up(touch(2)), false);
  assert.equal(f.up(touch(1)), false);
  assert.deepEqual(f.down(touch(3)), {draw: true, cancel: null});
});

test('a finger landing while a pen draws is a palm: the pen draws on', () => {
  const f = new PointerFilter();
  f.down(pen(9, 0));
  assert.deepEqual(f.down(touch(1, 5)), {draw: false, cancel: null});
  assert.ok(f.owns(9));
});

test('touches are ignored while a pen is down and just after it lifts', () => {
  const f = new PointerFilter();
  assert.equal(f.down(pen(9, 100)).draw, true);
  assert.equal(f.down(touch(1, 150)).draw, false);
  assert.equal(f.up(pen(9, 200)), true);
  assert.equal(f.down(touch(1, 200 + kPalmGraceMs - 1)).draw, false);
  assert.equal(f.down(touch(1, 200 + kPalmGraceMs + 1)).draw, true);
});

test('a pen landing throws away the stroke a palm had started', () => {
  const f = new PointerFilter();
  assert.equal(f.down(touch(1, 0)).draw, true);
  assert.deepEqual(f.down(pen(9, 10)), {draw: true, cancel: 1});
  assert.ok(f.owns(9) && !f.owns(1));
  assert.equal(f.up(touch(1, 20)), false);
});
