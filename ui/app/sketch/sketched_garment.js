// A garment being sketched on a scan's body, kept in step with the daemon. The garment is what the
// sketch's actions make (sketch_history.js): its strokes fitted (POST .../garments {strokes}), then
// its control-point moves applied (PATCH {moves}). Each change is previewed coarse first
// (density 0: tens of milliseconds on the station) and then refined, so a stroke shows its garment
// at once; while a control point is dragged only the newest position is sent, one request at a
// time, so the garment follows the finger without a queue building up behind it.

import {SketchHistory} from './sketch_history.js';

export const kPreviewDensity = 0;
export const kRefinedDensity = 2;
// The refined garment waits for the hand to rest (off the screen) this long: the next stroke of
// an outline must not queue behind a refinement of the strokes before it.
export const kRefineDelayMs = 250;

const curveKey = (curve) => `${curve.segment}/${curve.role}`;

export class SketchedGarment {
  // on: {garment(record, {refined}), removed(id), message(text or null), busy(bool)}
  constructor(api, scanId, on, {category = 'skirt', over = null} = {}) {
    this.api = api;
    this.scanId = scanId;
    this.on = on;
    this.category = category;
    this.over = over;
    this.history = new SketchHistory();
    this.record = null;       // the garment as the daemon last answered
    this.work = Promise.resolve();
    this.pendingDrag = null;  // the newest drag position not sent yet
    this.dragging = false;
    this.refineTimer = null;
    this.refineDone = Promise.resolve();
    this.handDown = false;  // a finger or pen on the sketch: the next stroke is coming
    this.dragSent = Promise.resolve();
  }

  // Refines once nothing has changed for kRefineDelayMs; any change before then puts it off.
  scheduleRefine() {
    this.cancelRefine();
    this.refineDone = new Promise((resolve) => {
      const wait = () => {
        this.refineTimer = setTimeout(() => {
          if (this.handDown) return wait();
          this.refineTimer = null;
          this.queue(() => this.refine()).then(resolve);
        }, kRefineDelayMs);
      };
      wait();
      this.resolveRefine = resolve;
    });
  }

  cancelRefine() {
    if (this.refineTimer === null) return;
    clearTimeout(this.refineTimer);
    this.refineTimer = null;
    this.resolveRefine();
  }

  // Resolves when every change asked for is made and the garment refined.
  async settled() {
    await this.dragSent;
    await this.work;
    await this.refineDone;
    await this.work;
  }

  get outline() { return this.record?.sketch ?? null; }

  // Runs changes one after another; a failed one says why and leaves the garment as it was.
  queue(task) {
    this.work = this.work.then(async () => {
      this.on.busy(true);
      try {
        await task();
      } catch (error) {
        this.on.message(error.message);
      } finally {
        this.on.busy(false);
      }
    });
    return this.work;
  }

  strokesDocument() {
    return {format: 'scanstation-strokes', version: 1, category: this.category, strokes: this.history.strokes()};
  }

  addStroke(stroke) {
    this.cancelRefine();
    this.history.push({kind: 'stroke', stroke});
    return this.queue(() => this.refit());
  }

  setCategory(category) {
    this.cancelRefine();
    this.category = category;
    return this.queue(() => this.refit());
  }

  // From the strokes again: a new garment in place of the old, the moves made on it applied again.
  async refit() {
    const previous = this.record;
    if (this.history.strokes().length === 0) {
      this.record = null;
      if (previous) await this.remove(previous);
      this.on.message(null);
      return;
    }
    let record;
    try {
      record = await this.api.addGarment(this.scanId, {strokes: this.strokesDocument(), density: kPreviewDensity,
                                                       ...(this.over ? {over: this.over} : {})});
    } catch (error) {
      if (error.status !== 422) throw error;
      // An outline that makes no garment (422: no side drawn yet, or no longer after an undo) is
      // a hint to keep drawing; the garment shown is always what the strokes make.
      this.record = null;
      if (previous) await this.remove(previous);
      return this.on.message(error.message);
    }
    const moves = this.movesOn(record.sketch);
    if (moves.length) record = (await this.api.changeGarment(this.scanId, record.id, {moves, density: kPreviewDensity})).garment;
    this.record = record;
    this.on.message(null);
    await this.on.garment(record, {refined: false});
    if (previous) await this.remove(previous);
    this.scheduleRefine();
  }

  // The history's moves as the API takes them, on the curves of this outline (the last move of
  // a point wins; moves of curves the outline no longer has are dropped).
  movesOn(outline) {
    const index = new Map(outline.curves.map((c, i) => [curveKey(c), i]));
    const last = new Map();
    for (const move of this.history.moves()) {
      const curve = index.get(curveKey(move.curve));
      if (curve === undefined || move.point >= outline.curves[curve].controls.length) continue;
      last.set(`${curve}:${move.point}`, {curve, point: move.point, to: move.to});
    }
    return [...last.values()];
  }

  async refine() {
    if (!this.record || this.dragging) return;
    const {garment} = await this.api.changeGarment(this.scanId, this.record.id, {density: kRefinedDensity});
    this.record = garment;
    await this.on.garment(garment, {refined: true});
  }

  async remove(record) {
    await this.api.removeGarment(this.scanId, record.id);
    this.on.removed(record.id);
  }

  // A control point dragged (curve and point indices of the current outline) to `to`, in body mm;
  // done when the finger lifts: then the move joins the history and the garment is refined.
  drag(curve, point, to, done) {
    if (!this.record) return;
    this.cancelRefine();
    if (!this.dragging) {
      this.dragging = true;
      this.dragStart = {curve: {...this.record.sketch.curves[curve]}, from: this.record.sketch.curves[curve].controls[point]};
    }
    this.pendingDrag = {curve, point, to};
    if (done) {
      const {curve: c, from} = this.dragStart;
      this.history.push({kind: 'move', curve: {segment: c.segment, role: c.role}, point, from, to});
    }
    if (!this.sendingDrag) this.dragSent = this.sendDrag(done);
    else if (done) this.finishAfterDrag = true;
  }

  async sendDrag(done) {
    this.sendingDrag = true;
    let finish = done;
    while (this.pendingDrag) {
      const move = this.pendingDrag;
      this.pendingDrag = null;
      await this.queue(async () => {
        const {garment} = await this.api.changeGarment(this.scanId, this.record.id, {moves: [move], density: kPreviewDensity});
        this.record = garment;
        await this.on.garment(garment, {refined: false});
      });
      finish = finish || this.finishAfterDrag;
    }
    this.sendingDrag = false;
    if (finish) {
      this.finishAfterDrag = false;
      this.dragging = false;
      this.scheduleRefine();
    }
  }

  undo() { return this.step(this.history.undo(), 'undo'); }
  redo() { return this.step(this.history.redo(), 'redo'); }

  // A move undone or redone is one PATCH of its point; a stroke changes the fit itself.
  step(action, direction) {
    if (!action) return this.work;
    this.cancelRefine();
    if (action.kind === 'stroke') return this.queue(() => this.refit());
    return this.queue(async () => {
      const curve = this.record?.sketch.curves.findIndex((c) => curveKey(c) === curveKey(action.curve)) ?? -1;
      if (curve < 0) return;
      const to = direction === 'undo' ? action.from : action.to;
      const {garment} = await this.api.changeGarment(this.scanId, this.record.id,
                                                     {moves: [{curve, point: action.point, to}], density: kPreviewDensity});
      this.record = garment;
      await this.on.garment(garment, {refined: false});
      this.scheduleRefine();
    });
  }

  clear() {
    this.cancelRefine();
    this.history.clear();
    return this.queue(() => this.refit());
  }

  // The garment is kept as it is (it stays on the body, a layer like any other); call once
  // settled(), so that it is the refined one.
  finish() {
    const record = this.record;
    this.record = null;
    this.history.clear();
    return record;
  }
}
