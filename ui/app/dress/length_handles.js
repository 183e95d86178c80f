// Lengths set by a drag on the body (the thesis's horizontal strokes): in the front view, each
// edge of the chosen garment (hem, sleeve, waist, leg hem, neckline) is a line across the part it
// belongs to; a finger drags it up or down, and on release the garment gets a level stroke across
// that part at the new height (PATCH {strokes: {edge: [[x, y], ...]}}), which the daemon checks
// and fits. The layer listens on the stage before the 3D view does, and takes only touches that
// land on a line, so a drag anywhere else still turns the body.

import {beginOverlayFrame} from '../overlay_canvas.js';

const kGrabPx = 36;

// The body parts an edge is measured across (glb part names); the first that exists at a height.
export function edgeParts(edge) {
  if (/sleeve/.test(edge)) return [['left_arm'], ['right_arm']];
  if (/leg/.test(edge)) return [['left_leg'], ['right_leg']];
  return [['torso', 'chest'], ['left_leg', 'right_leg']];
}

export function edgeLabel(edge) {
  return {hem: 'Hem', sleeve: 'Sleeve', waist: 'Waist', leg_hem: 'Leg length', neckline: 'Neckline'}[edge]
    ?? edge.replaceAll('_', ' ');
}

export class LengthHandles {
  // on.change(edge, points): a level stroke, body mm, for the edge.
  constructor(stage, canvas, viewer, on) {
    Object.assign(this, {stage, canvas, viewer, on});
    this.context = canvas.getContext('2d');
    this.edges = [];   // [{name, y, min, max}]
    this.drag = null;  // {edge, pointerId}
    this.enabled = false;
    canvas.style.pointerEvents = 'none';
    stage.addEventListener('pointerdown', (e) => this.down(e), {capture: true});
    stage.addEventListener('pointermove', (e) => this.move(e), {capture: true});
    stage.addEventListener('pointerup', (e) => this.up(e), {capture: true});
    stage.addEventListener('pointercancel', (e) => this.up(e), {capture: true});
    viewer.onViewChange(() => this.redraw());
    new ResizeObserver(() => this.redraw()).observe(canvas);
  }

  // The garment's edges with their heights (mm above the floor) and ranges, or none.
  show(edges) {
    this.edges = edges.map((e) => ({...e}));
    this.enabled = edges.length > 0;
    this.canvas.hidden = !this.enabled;
    this.redraw();
  }

  extent(edge, y) {
    for (const parts of edgeParts(edge)) {
      const spans = parts.map((p) => this.viewer.partExtentAt(p, y)).filter(Boolean);
      if (spans.length) return [Math.min(...spans.map((s) => s[0])), Math.max(...spans.map((s) => s[1]))];
    }
    return null;
  }

  local(event) {
    const box = this.canvas.getBoundingClientRect();
    return [event.clientX - box.left, event.clientY - box.top];
  }

  down(event) {
    if (!this.enabled || this.drag) return;
    const [px, py] = this.local(event);
    let best = null;
    for (const edge of this.edges) {
      const span = this.extent(edge.name, edge.y);
      if (!span) continue;
      const [x0, sy] = this.viewer.bodyToScreen([span[0], edge.y]);
      const [x1] = this.viewer.bodyToScreen([span[1], edge.y]);
      const d = Math.abs(py - sy);
      if (d < kGrabPx && px > x0 - kGrabPx && px < x1 + 4 * kGrabPx && (!best || d < best.d)) best = {edge, d};
    }
    if (!best) return;
    event.stopPropagation();  // the 3D view does not turn under a dragged line
    this.stage.setPointerCapture(event.pointerId);
    this.drag = {edge: best.edge, pointerId: event.pointerId};
  }

  move(event) {
    if (this.drag?.pointerId !== event.pointerId) return;
    event.stopPropagation();
    const {edge} = this.drag;
    const [, y] = this.viewer.screenToBody(this.local(event));
    edge.y = Math.min(edge.max, Math.max(edge.min, y));
    this.redraw();
  }

  up(event) {
    if (this.drag?.pointerId !== event.pointerId) return;
    event.stopPropagation();
    const {edge} = this.drag;
    this.drag = null;
    const span = this.extent(edge.name, edge.y);
    if (!span) return this.redraw();
    // Across the middle of the part, clear of its sides, where the daemon's crossing check is sure.
    const inset = 0.15 * (span[1] - span[0]);
    const points = [0, 0.25, 0.5, 0.75, 1].map((f) => [span[0] + inset + f * (span[1] - span[0] - 2 * inset), edge.y]);
    this.on.change(edge.name, points.map(([x, y]) => [Math.round(x * 10) / 10, Math.round(y * 10) / 10]));
  }

  redraw() {
    const g = this.context;
    beginOverlayFrame(this.canvas, g);
    if (!this.enabled) return;
    g.font = 'bold 18px "Liberation Sans", Arial, sans-serif';
    for (const edge of this.edges) {
      const span = this.extent(edge.name, edge.y);
      if (!span) continue;
      const [x0, y] = this.viewer.bodyToScreen([span[0] - 40, edge.y]);
      const [x1] = this.viewer.bodyToScreen([span[1] + 40, edge.y]);
      const active = this.drag?.edge === edge;
      g.setLineDash(active ? [] : [10, 8]);
      g.lineWidth = active ? 5 : 3;
      g.strokeStyle = '#1f5fbf';
      g.beginPath();
      g.moveTo(x0, y);
      g.lineTo(x1, y);
      g.stroke();
      g.setLineDash([]);
      g.fillStyle = '#1f5fbf';
      g.beginPath();
      g.arc(x1 + 14, y, 14, 0, 2 * Math.PI);
      g.fill();
      g.fillStyle = '#1d1f24';
      g.fillText(`${edgeLabel(edge.name)} — drag`, x1 + 34, y + 6);
    }
  }
}
