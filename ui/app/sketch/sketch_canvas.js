// The sketch layer: a canvas over the 3D view, locked to the front, on which a finger or pen draws
// a garment's outline and drags the fitted outline's control points. Strokes are kept in body
// millimetres (the viewer maps screen pixels to the front-view plane), so they stay on the body
// whatever the canvas's size; everything is drawn again from them when the view changes.

import {PointerFilter} from './pointer_filter.js';
import {sampleSpline} from './cardinal_spline.js';
import {beginOverlayFrame} from '../overlay_canvas.js';

const kControlHitPx = 28;  // a 56 px target around each control point: a fingertip, not a mouse

export class SketchCanvas {
  // viewer: screenToBody / bodyToScreen / onViewChange (viewer/body_viewer.js).
  // on: {handDown(bool), strokeEnd(stroke), controlDrag(curveIndex, point, to, done)}.
  constructor(canvas, viewer, on) {
    this.canvas = canvas;
    this.viewer = viewer;
    this.on = on;
    this.context = canvas.getContext('2d');
    this.filter = new PointerFilter();
    this.strokes = [];     // finished strokes: {points, t, pressure}, body mm
    this.live = null;      // the stroke being drawn, same form, with its start time
    this.outline = null;   // the fitted outline (the garment's sketch): curves with controls
    this.drag = null;      // {pointerId, curve, point, to}
    this.enabled = false;
    // 'draw': every touch is a stroke (one may start on a control point: a hem starts at a
    // side's corner); 'adjust': a touch on a control point drags it, and nothing is drawn.
    this.tool = 'draw';
    canvas.style.touchAction = 'none';
    for (const type of ['pointerdown', 'pointermove', 'pointerup', 'pointercancel'])
      canvas.addEventListener(type, (event) => this[type](event));
    new ResizeObserver(() => this.redraw()).observe(canvas);
    viewer.onViewChange(() => this.redraw());
  }

  setEnabled(enabled) {
    this.enabled = enabled;
    this.canvas.hidden = !enabled;
    this.redraw();
  }

  setTool(tool) { this.tool = tool; this.redraw(); }
  setStrokes(strokes) { this.strokes = strokes; this.redraw(); }
  setOutline(outline) { this.outline = outline; this.redraw(); }

  localPoint(event) {
    const box = this.canvas.getBoundingClientRect();
    return [event.clientX - box.left, event.clientY - box.top];
  }

  nearestControl(px) {
    let best = null;
    (this.outline?.curves ?? []).forEach((curve, c) => curve.controls.forEach((control, i) => {
      const [sx, sy] = this.viewer.bodyToScreen(control);
      const d = Math.hypot(sx - px[0], sy - px[1]);
      if (d < kControlHitPx && (!best || d < best.d)) best = {curve: c, point: i, d};
    }));
    return best;
  }

  pointerdown(event) {
    if (!this.enabled) return;
    const {draw, cancel} = this.filter.down(event);
    if (cancel !== null) {
      this.live = null;
      if (this.drag) this.endDrag();  // where the finger had taken it
      this.redraw();
    }
    if (!draw) return;
    this.on.handDown(true);
    this.canvas.setPointerCapture(event.pointerId);
    if (this.tool === 'adjust') {
      const hit = this.nearestControl(this.localPoint(event));
      if (hit) this.drag = {pointerId: event.pointerId, curve: hit.curve, point: hit.point,
                            to: this.outline.curves[hit.curve].controls[hit.point]};
      else this.pointerup(event);  // a touch beside every point does nothing
      return;
    }
    this.live = {points: [], t: [], pressure: [], start: event.timeStamp};
    this.addPoint(event);
  }

  pointermove(event) {
    if (!this.filter.owns(event.pointerId)) return;
    if (this.drag) return this.dragTo(event, false);
    if (!this.live) return;
    // Coalesced events hold every point the digitiser sent since the last frame: a fast stroke
    // keeps its shape.
    for (const e of event.getCoalescedEvents?.() ?? [event]) this.addPoint(e);
    this.redraw();
  }

  pointerup(event) {
    if (!this.filter.up(event)) return;
    this.on.handDown(false);
    if (this.drag) return this.dragTo(event, true);
    if (!this.live) return;
    if (event.type === 'pointerup') this.addPoint(event);
    const {start, ...stroke} = this.live;
    this.live = null;
    this.redraw();
    if (event.type === 'pointerup' && stroke.points.length >= 2) this.on.strokeEnd(stroke);
  }

  pointercancel(event) { this.pointerup(event); }

  addPoint(event) {
    const point = this.viewer.screenToBody(this.localPoint(event));
    const last = this.live.points.at(-1);
    if (last && last[0] === point[0] && last[1] === point[1]) return;
    this.live.points.push(point.map((v) => Math.round(v * 100) / 100));
    this.live.t.push(Math.max(this.live.t.at(-1) ?? 0, Math.round(event.timeStamp - this.live.start)));
    // A mouse or a finger reports 0.5 or 0 when it knows no pressure; only a pen's is kept.
    this.live.pressure.push(event.pointerType === 'pen' ? event.pressure : 0.5);
  }

  dragTo(event, done) {
    const to = this.viewer.screenToBody(this.localPoint(event)).map((v) => Math.round(v * 100) / 100);
    const {curve, point} = this.drag;
    this.outline.curves[curve].controls[point] = to;
    this.drag.to = to;
    if (done) this.drag = null;
    this.redraw();
    this.on.controlDrag(curve, point, to, done);
  }

  endDrag() {
    const {curve, point, to} = this.drag;
    this.drag = null;
    this.on.controlDrag(curve, point, to, true);
  }

  redraw() {
    const g = this.context;
    beginOverlayFrame(this.canvas, g);
    if (!this.enabled) return;
    const toScreen = (p) => this.viewer.bodyToScreen(p);
    g.lineCap = g.lineJoin = 'round';
    for (const stroke of this.strokes) this.drawPolyline(stroke.points.map(toScreen), 'rgba(60, 60, 70, 0.55)', 4);
    if (this.live) this.drawPolyline(this.live.points.map(toScreen), 'rgba(30, 30, 40, 0.9)', 5);
    for (const curve of this.outline?.curves ?? []) {
      const line = sampleSpline(curve.controls, curve.spline_tension ?? 0.5, 4).map(toScreen);
      this.drawPolyline(line, '#d7263d', 3);
      for (const control of curve.controls) {
        const [x, y] = toScreen(control);
        g.beginPath();
        g.arc(x, y, this.tool === 'adjust' ? 11 : 6, 0, 2 * Math.PI);
        g.fillStyle = '#ffd23f';
        g.fill();
        g.lineWidth = 2;
        g.strokeStyle = '#5a4300';
        g.stroke();
      }
    }
  }

  // A polyline drawn through its points' midpoints with quadratic curves: smooth as it is drawn.
  drawPolyline(points, colour, width) {
    if (points.length < 2) return;
    const g = this.context;
    g.beginPath();
    g.moveTo(...points[0]);
    for (let i = 1; i + 1 < points.length; ++i)
      g.quadraticCurveTo(points[i][0], points[i][1], (points[i][0] + points[i + 1][0]) / 2, (points[i][1] + points[i + 1][1]) / 2);
    g.lineTo(...points.at(-1));
    g.strokeStyle = colour;
    g.lineWidth = width;
    g.stroke();
  }
}
