import {test} from 'node:test';
import assert from 'node:assert/strict';
import {explainFailure, stageBar} from '../../app/screens/scan.js';
import {measurementRows} from '../../app/screens/body.js';
import {cssColour} from '../../app/screens/dress.js';
import {edgeParts} from '../../app/dress/length_handles.js';
import {formatDuration} from '../../app/dom.js';

test('a failure is told as what happened and what to do, from the daemon\'s reason', () => {
  assert.match(explainFailure('capture: the door interlock opened 400 ms into the scan').title, /door opened/);
  assert.match(explainFailure('group 2: front-low: disconnected after 5 frames').title, /camera stopped/);
  assert.match(explainFailure('stopped: the daemon was shut down').title, /restarted/);
  assert.match(explainFailure('body: no closed contour at the waist').title, /could not be made/);
});

test('the three bars follow the daemon\'s four stages', () => {
  const scan = (state, stage, progress) => ({state, stage, progress});
  assert.equal(stageBar('capture', scan('capturing', 'capture', 0.5)), 0.5);
  assert.equal(stageBar('process', scan('capturing', 'capture', 0.5)), 0);
  assert.equal(stageBar('capture', scan('processing', 'process', 0)), 1);
  assert.equal(stageBar('body', scan('processing', 'body', 0.5)), 0.25);
  assert.equal(stageBar('body', scan('processing', 'export', 0)), 0.5);
  assert.equal(stageBar('body', scan('ready', 'export', 1)), 1);
  assert.equal(stageBar('capture', null), 0);
});

test('measurements in centimetres, the ones a body lacks left out', () => {
  const rows = measurementRows({stature: {value: 1781.4}, girths: {waist: {value: 812.04}}, lengths: {}});
  assert.deepEqual(rows, [['Height', '178.1 cm'], ['Waist', '81.2 cm']]);
});

test('library colours (linear) shown in sRGB', () => {
  assert.equal(cssColour([1, 1, 1, 1]), '#ffffff');
  assert.equal(cssColour([0, 0, 0, 1]), '#000000');
  assert.equal(cssColour([0.2159, 0, 0, 1]), '#800000');
});

test('each edge is measured across its part', () => {
  assert.deepEqual(edgeParts('sleeve')[0], ['left_arm']);
  assert.deepEqual(edgeParts('leg_hem')[0], ['left_leg']);
  assert.deepEqual(edgeParts('hem')[0], ['torso', 'chest']);
});

test('retention periods and link lifetimes read as a person says them', () => {
  assert.equal(formatDuration(86400), '24 hours');
  assert.equal(formatDuration(7 * 86400), '7 days');
  assert.equal(formatDuration(3600), '1 hour');
  assert.equal(formatDuration(1800), '30 minutes');
  assert.equal(formatDuration(900), '15 minutes');
  assert.equal(formatDuration(60), '1 minute');
  assert.equal(formatDuration(20), '1 minute');
});
