// Which pointers may draw. A pen on a touch panel comes with a palm resting beside it: while a
// pen is down, and for a moment after it lifts, touches are ignored (palm rejection), and a
// stroke a palm had started when the pen lands is thrown away. A second finger landing while one
// draws makes a gesture (pinch, pan) of both: the first finger's stroke is thrown away too.

export const kPalmGraceMs = 400;

export class PointerFilter {
  constructor() {
    this.drawing = null;  // {pointerId, pointerType} of the stroke being drawn
    this.penDown = false;
    this.penUpAt = -Infinity;
  }

  // A pointerdown: {draw} says whether it starts a stroke; {cancel} names a pointer whose stroke
  // must be thrown away (a palm's, under a pen that has just landed).
  down({pointerId, pointerType, timeStamp}) {
    if (pointerType === 'pen') {
      const cancel = this.drawing && this.drawing.pointerType !== 'pen' ? this.drawing.pointerId : null;
      this.penDown = true;
      this.drawing = {pointerId, pointerType};
      return {draw: true, cancel};
    }
    if (this.penDown || timeStamp - this.penUpAt < kPalmGraceMs) return {draw: false, cancel: null};
    if (this.drawing) {
      // A second finger: the two are pinching or panning the view, and the first was no stroke.
      const cancel = this.drawing.pointerType === 'pen' ? null : this.drawing.pointerId;
      if (cancel !== null) this.drawing = null;
      return {draw: false, cancel};
    }
    this.drawing = {pointerId, pointerType};
    return {draw: true, cancel: null};
  }

  // Whether a move or up of this pointer belongs to the stroke being drawn.
  owns(pointerId) { return this.drawing?.pointerId === pointerId; }

  // A pointerup or pointercancel: whether it ended the stroke being drawn.
  up({pointerId, pointerType, timeStamp}) {
    if (pointerType === 'pen') {
      this.penDown = false;
      this.penUpAt = timeStamp;
    }
    if (!this.owns(pointerId)) return false;
    this.drawing = null;
    return true;
  }
}
