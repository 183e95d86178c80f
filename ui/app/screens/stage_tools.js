// The 3D view's own buttons: front, side and back views and reset; surface, mesh or points;
// the body's colour.
import {$, $$} from '../dom.js';

export function stageTools(station) {
  const {viewer} = station;
  for (const button of $$('[data-view]'))
    button.addEventListener('click', () => (button.dataset.view === 'reset' ? viewer.resetView() : viewer.setView(button.dataset.view)));
  for (const button of $$('[data-display]'))
    button.addEventListener('click', () => {
      viewer.setDisplay(button.dataset.display);
      for (const b of $$('[data-display]')) b.setAttribute('aria-pressed', String(b === button));
    });
  $('#body-colour').addEventListener('input', (event) => viewer.setBodyColour(event.target.value));
}
