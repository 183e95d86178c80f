// Sketching a garment: the front view locked, the outline drawn with a finger or a pen, the
// fitted splines and their control points shown after each stroke, the garment on the body as
// soon as the outline makes one (a coarse preview, then the refined garment), control points
// dragged with the garment following live; undo, redo, clear; the kind of garment.
import {$, $$} from '../dom.js';
import {SketchCanvas} from '../sketch/sketch_canvas.js';
import {SketchedGarment} from '../sketch/sketched_garment.js';

export function sketchScreen(station) {
  let sketch = null;
  let category = 'skirt';
  // The figure the issue names: from a finger's lift to its garment's preview on screen.
  let strokeEndedAt = null;
  station.figures.strokeToPreview = [];
  const message = (text) => { $('#sketch-message').textContent = text ?? ''; };

  const canvas = new SketchCanvas($('#sketch-layer'), station.viewer, {
    handDown(down) { if (sketch) sketch.handDown = down; },
    strokeEnd(stroke) {
      strokeEndedAt = performance.now();
      canvas.setStrokes([...sketch.history.strokes(), stroke]);
      sketch.addStroke(stroke);
      buttons();
    },
    controlDrag(curve, point, to, done) {
      strokeEndedAt = null;
      sketch.drag(curve, point, to, done);
      if (done) buttons();
    },
  });

  function start() {
    sketch = new SketchedGarment(station.api, station.session.scanId, {
      async garment(record, {refined}) {
        const answered = performance.now();
        await station.wardrobe.show(record);
        if (!refined && strokeEndedAt !== null) {
          const ended = strokeEndedAt, shown = performance.now();
          const daemon = station.api.daemonMs('POST', station.api.garmentsPath(station.session.scanId));
          strokeEndedAt = null;
          // The viewer draws in the next animation frame, before this callback of the same frame.
          requestAnimationFrame(() => {
            const now = performance.now();
            station.figures.strokeToPreview.push({totalMs: now - ended, fitMs: answered - ended, daemonMs: daemon, meshMs: shown - answered, frameMs: now - shown});
          });
        }
        // The canvas edits its own copy: the record keeps the outline as the daemon fitted it.
        canvas.setOutline(structuredClone(record.sketch));
        station.hint(refined ? '' : 'Refining…');
        document.body.dataset.sketchGarment = refined ? 'refined' : 'preview';
      },
      removed: (id) => station.wardrobe.forget(id),
      message,
      busy: (on) => { document.body.dataset.sketchBusy = String(on); },
    }, {category, over: station.wardrobe.top?.id ?? null});
    station.sketch = sketch;  // for the browser tests
    canvas.setStrokes([]);
    canvas.setOutline(null);
    message(null);
    buttons();
  }

  function buttons() {
    $('#sketch-undo').disabled = !sketch?.history.canUndo;
    $('#sketch-redo').disabled = !sketch?.history.canRedo;
    $('#sketch-clear').disabled = !sketch?.history.canUndo;
  }

  async function after(step) {
    await step;
    canvas.setStrokes(sketch.history.strokes());
    canvas.setOutline(sketch.outline ? structuredClone(sketch.outline) : null);
    buttons();
  }

  function setTool(tool) {
    canvas.setTool(tool);
    for (const b of $$('[data-tool]')) b.setAttribute('aria-checked', String(b.dataset.tool === tool));
    station.hint(tool === 'adjust' ? 'Drag a yellow point to reshape the outline.' : 'Draw the outline with your finger.');
  }
  for (const button of $$('[data-tool]')) button.addEventListener('click', () => setTool(button.dataset.tool));

  $('#sketch-undo').addEventListener('click', () => after(sketch.undo()));
  $('#sketch-redo').addEventListener('click', () => after(sketch.redo()));
  $('#sketch-clear').addEventListener('click', () => after(sketch.clear()));
  for (const button of $$('[data-category]'))
    button.addEventListener('click', () => {
      category = button.dataset.category;
      for (const b of $$('[data-category]')) b.setAttribute('aria-checked', String(b === button));
      if (sketch) after(sketch.setCategory(category));
    });
  $('#sketch-done').addEventListener('click', async () => {
    await sketch.settled();
    sketch.finish();
    station.show('dress');
  });

  return {
    stage: true,
    idle: true,
    async enter() {
      station.lockFront(true, $('#sketch-layer'));
      try {
        await station.loadBody();
      } catch (error) {
        station.hint(error.message);
      }
      start();
      setTool('draw');
      canvas.setEnabled(true);
    },
    leave() {
      canvas.setEnabled(false);
      station.lockFront(false);
      station.hint('');
    },
  };
}
