// A 2D canvas drawn over the 3D view (the sketch, the length lines), ready for a frame: its
// backing store matches its CSS size at the screen's pixel ratio (resized only when that changed,
// since resizing reallocates it, and a drag redraws every pointer move), drawn in CSS pixels,
// cleared. Returns its CSS size.
export function beginOverlayFrame(canvas, g) {
  const ratio = Math.min(window.devicePixelRatio || 1, 2);
  const width = canvas.clientWidth, height = canvas.clientHeight;
  if (canvas.width !== Math.round(width * ratio) || canvas.height !== Math.round(height * ratio)) {
    canvas.width = Math.round(width * ratio);
    canvas.height = Math.round(height * ratio);
  }
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  g.clearRect(0, 0, width, height);
  return {width, height};
}
