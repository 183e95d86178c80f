// Undo and redo of a sketch. A sketch is what was done to it, in order: strokes drawn ({kind: 'stroke', stroke})
// and control points moved ({kind: 'move', curve: {segment, role}, point, from, to}); the garment is whatever those actions make. Undo moves the last action to the
// redo stack; a new action clears that stack, as every editor does.

export class SketchHistory {
  constructor() {
    this.done = [];
    this.undone = [];
  }

  push(action) {
    this.done.push(action);
    this.undone = [];
  }

  undo() {
    const action = this.done.pop();
    if (action) this.undone.push(action);
    return action ?? null;
  }

  redo() {
    const action = this.undone.pop();
    if (action) this.done.push(action);
    return action ?? null;
  }

  clear() {
    this.done = [];
    this.undone = [];
  }

  get canUndo() { return this.done.length > 0; }
  get canRedo() { return this.undone.length > 0; }
  strokes() { return this.done.filter((a) => a.kind === 'stroke').map((a) => a.stroke); }
  // Every control-point move, in order; a refit from the strokes applies them again, each to the
  // curve it was made on (found by its segment and role: the refit numbers curves afresh).
  moves() { return this.done.filter((a) => a.kind === 'move'); }
}
