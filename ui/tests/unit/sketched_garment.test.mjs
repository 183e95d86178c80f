import {test} from 'node:test';
import assert from 'node:assert/strict';
import {SketchedGarment, kPreviewDensity, kRefinedDensity, kRefineDelayMs} from '../../app/sketch/sketched_garment.js';
import {ApiError} from '../../app/api.js';

// The daemon as far as a sketch sees it: a garment per POST, whose outline has one curve per
// stroke (trunk low side first, then high side), and PATCHes that move controls.
class FakeApi {
  constructor() {
    this.calls = [];
    this.garments = new Map();
    this.next = 1;
    this.patchGate = null;  // a promise a PATCH waits on, to hold a drag's request in flight
  }
  async addGarment(scanId, request) {
    this.calls.push(['POST', request]);
    const strokes = request.strokes.strokes;
    if (strokes.length < 2) throw new ApiError(422, 'unprocessable', 'sketch: draw both sides of the garment');
    const roles = ['low_side', 'high_side', 'bottom_edge'];
    const sketch = {category: request.strokes.category, tension: 0.5,
                    curves: strokes.map((s, i) => ({segment: 'trunk', role: roles[i], inner: false, controls: s.points.map((p) => [...p])}))};
    const garment = {id: `g${this.next++}`, revision: 1, pattern: `sketched_${sketch.category}`, params: {density: request.density}, sketch};
    this.garments.set(garment.id, garment);
    return structuredClone(garment);
  }
  async changeGarment(scanId, id, change) {
    this.calls.push(['PATCH', id, change]);
    if (this.patchGate) await this.patchGate;
    const g = this.garments.get(id);
    for (const m of change.moves ?? []) g.sketch.curves[m.curve].controls[m.point] = m.to;
    if (change.density !== undefined) g.params.density = change.density;
    g.revision += 1;
    return {garment: structuredClone(g), refitted: []};
  }
  async removeGarment(scanId, id) {
    this.calls.push(['DELETE', id]);
    this.garments.delete(id);
    return {};
  }
}

function sketchOn(api) {
  const seen = {garments: [], removed: [], messages: []};
  const sketch = new SketchedGarment(api, 'scan1', {
    garment: async (record, {refined}) => seen.garments.push([record.id, refined, record.params.density]),
    removed: (id) => seen.removed.push(id),
    message: (text) => seen.messages.push(text),
    busy: () => {},
  });
  return {sketch, seen};
}

const stroke = (x) => ({points: [[x, 1000], [x, 900], [x, 800]]});

test('an outline not complete yet is a hint; once it is, a preview then the refined garment', async () => {
  const api = new FakeApi();
  const {sketch, seen} = sketchOn(api);
  await sketch.addStroke(stroke(-150));
  assert.deepEqual(seen.messages, ['sketch: draw both sides of the garment']);
  assert.deepEqual(seen.garments, []);
  await sketch.addStroke(stroke(150));
  assert.deepEqual(seen.garments, [['g1', false, kPreviewDensity]], 'the preview at once');
  await sketch.settled();
  assert.deepEqual(seen.garments, [['g1', false, kPreviewDensity], ['g1', true, kRefinedDensity]]);
  assert.equal(seen.messages.at(-1), null);
});

test('a new stroke refits: a new garment in place of the old, with the moves made on it applied again', async () => {
  const api = new FakeApi();
  const {sketch, seen} = sketchOn(api);
  await sketch.addStroke(stroke(-150));
  await sketch.addStroke(stroke(150));
  sketch.drag(1, 2, [190, 800], true);  // the high side's lowest control, out by 40 mm
  await sketch.work;
  await sketch.addStroke({points: [[-160, 790], [0, 785], [160, 790]]});
  assert.deepEqual(seen.removed, ['g1']);
  const g2 = api.garments.get('g2');
  assert.deepEqual(g2.sketch.curves[1].controls[2], [190, 800]);
  assert.equal(sketch.record.id, 'g2');
  const reapplied = api.calls.find(([verb, id, change]) => verb === 'PATCH' && id === 'g2' && change.moves);
  assert.deepEqual(reapplied[2].moves, [{curve: 1, point: 2, to: [190, 800]}]);
});

test('a drag sends only the newest position while a request is in flight, then refines once', async () => {
  const api = new FakeApi();
  const {sketch} = sketchOn(api);
  await sketch.addStroke(stroke(-150));
  await sketch.addStroke(stroke(150));
  api.calls = [];
  let open;
  api.patchGate = new Promise((r) => { open = r; });
  sketch.drag(0, 1, [-160, 900], false);
  for (let x = -161; x >= -170; --x) sketch.drag(0, 1, [x, 900], false);
  sketch.drag(0, 1, [-171, 900], true);
  api.patchGate = null;
  open();
  await sketch.settled();
  const patches = api.calls.filter(([verb]) => verb === 'PATCH');
  assert.deepEqual(patches.map(([, , c]) => c.moves?.[0].to[0] ?? `density ${c.density}`), [-160, -171, `density ${kRefinedDensity}`]);
  assert.equal(sketch.history.moves().length, 1);
  assert.deepEqual(sketch.history.moves()[0].from, [-150, 900]);
});

test('undo of a move puts the point back by one PATCH; undo of a stroke refits without it', async () => {
  const api = new FakeApi();
  const {sketch, seen} = sketchOn(api);
  await sketch.addStroke(stroke(-150));
  await sketch.addStroke(stroke(150));
  sketch.drag(0, 0, [-170, 1000], true);
  await sketch.settled();
  await sketch.undo();
  assert.deepEqual(api.garments.get('g1').sketch.curves[0].controls[0], [-150, 1000]);
  await sketch.undo();
  assert.equal(sketch.record, null, 'one stroke left makes no garment');
  assert.deepEqual(seen.removed, ['g1']);
  await sketch.redo();
  assert.equal(sketch.record.id, 'g2');
});

test('no refinement starts while a finger is on the sketch: the next stroke never waits for one', async (t) => {
  t.mock.timers.enable({apis: ['setTimeout']});
  const api = new FakeApi();
  const {sketch, seen} = sketchOn(api);
  await sketch.addStroke(stroke(-150));
  await sketch.addStroke(stroke(150));
  sketch.handDown = true;  // the hem is being drawn
  t.mock.timers.tick(kRefineDelayMs * 4);
  await sketch.work;
  assert.deepEqual(seen.garments.map(([, refined]) => refined), [false], 'refined while the finger was down');
  sketch.handDown = false;
  t.mock.timers.tick(kRefineDelayMs);
  await sketch.settled();
  assert.deepEqual(seen.garments.map(([, refined]) => refined), [false, true]);
});
