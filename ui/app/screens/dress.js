// Dressing with the garment library: cards to put a garment on, and for each garment worn its
// eases (large sliders), its colour, its lengths (dragged on the body) and a way to take it off.
import {$, element} from '../dom.js';
import {LengthHandles} from '../dress/length_handles.js';

const kColours = ['#2f4b7c', '#a05195', '#d45087', '#f95d6a', '#ff7c43', '#ffa600', '#3d7a4a', '#f2f2f2', '#262626'];

export function cssColour(rgba) {
  const srgb = (v) => Math.round(255 * (v <= 0.0031308 ? 12.92 * v : 1.055 * v ** (1 / 2.4) - 0.055));
  return `#${rgba.slice(0, 3).map((v) => srgb(Math.min(1, Math.max(0, v))).toString(16).padStart(2, '0')).join('')}`;
}

export function dressScreen(station) {
  const {wardrobe} = station;
  let library = [];
  let libraryScan = null;
  let selected = null;  // the garment whose lengths are shown
  let active = false;
  const handles = new LengthHandles($('#stage'), $('#length-layer'), station.viewer, {
    change: (edge, points) => busy(`Setting the ${edge.replaceAll('_', ' ')}…`, () => wardrobe.change(selected, {strokes: {[edge]: points}})),
  });

  // One change at a time, with the station's answer (or its refusal) on the stage.
  let working = false;
  async function busy(text, task) {
    if (working) return;
    working = true;
    station.hint(text);
    try {
      await task();
      station.hint('');
    } catch (error) {
      station.hint(error.message);
    } finally {
      working = false;
      render();
    }
  }

  const patternOf = (record) => library.find((p) => p.name === record.pattern);

  function showLengths() {
    const record = selected && wardrobe.find(selected);
    const pattern = record && patternOf(record);
    const edges = (pattern?.parameters ?? []).filter((p) => p.kind === 'edge')
      .map((p) => ({name: p.name, y: record.params[p.name], min: p.min, max: p.max}));
    station.lockFront(edges.length > 0);
    handles.show(edges);
  }

  function card(pattern) {
    return element('button', {class: 'card', 'aria-label': `Put on ${pattern.name.replaceAll('_', ' ')}`,
                              onclick: () => busy(`Putting on the ${pattern.name.replaceAll('_', ' ')}…`, () => wardrobe.putOn(pattern.name))},
                   element('span', {class: 'swatch', style: {background: cssColour(pattern.colour)}}),
                   element('strong', {}, pattern.name.replaceAll('_', ' ')),
                   element('span', {class: 'hint'}, pattern.description));
  }

  function ease(record, spec) {
    const value = record.params[spec.name];
    const output = element('output', {}, `${Math.round(value)} ${spec.unit}`);
    const slider = element('input', {type: 'range', min: spec.min, max: spec.max, step: 1, value,
                                     'aria-label': `${spec.name.replaceAll('_', ' ')} of the ${record.pattern.replaceAll('_', ' ')}`,
                                     oninput: (e) => { output.textContent = `${e.target.value} ${spec.unit}`; },
                                     onchange: (e) => busy('Refitting…', () => wardrobe.change(record.id, {params: {[spec.name]: Number(e.target.value)}}))});
    return element('label', {}, `${spec.name.replaceAll('_', ' ')} `, output, slider);
  }

  function wornItem(record) {
    const name = record.pattern.replaceAll('_', ' ');
    const coveredBy = wardrobe.worn.find((g) => g.over === record.id);
    const pattern = patternOf(record);
    const hasEdges = pattern?.parameters.some((p) => p.kind === 'edge');
    return element('li', {class: record.id === selected ? 'selected' : ''},
      element('header', {},
        element('strong', {}, name),
        hasEdges ? element('button', {class: 'secondary', 'aria-pressed': String(record.id === selected),
                                      'aria-label': `Lengths of the ${name}`,
                                      onclick: () => { selected = selected === record.id ? null : record.id; render(); }}, 'Lengths') : '',
        element('button', {class: 'secondary', 'aria-label': `Take off the ${name}`, disabled: Boolean(coveredBy),
                           title: coveredBy ? `Take off the ${coveredBy.pattern.replaceAll('_', ' ')} first` : null,
                           onclick: () => busy(`Taking off the ${name}…`, async () => {
                             await wardrobe.takeOff(record.id);
                             if (selected === record.id) selected = null;
                           })}, 'Take off')),
      ...(pattern?.parameters ?? []).filter((p) => p.kind === 'ease').map((spec) => ease(record, spec)),
      element('div', {class: 'colours', role: 'group', 'aria-label': `Colour of the ${name}`},
        ...kColours.map((colour) => element('button', {style: {background: colour}, 'aria-label': `Colour ${colour}`,
                                                       'aria-pressed': String(record.colour === colour),
                                                       onclick: () => busy('', () => wardrobe.setColour(record.id, colour))}))));
  }

  function render() {
    if (!active) return;
    $('#library').replaceChildren(...library.map(card));
    $('#worn').replaceChildren(...(wardrobe.worn.length ? wardrobe.worn.map(wornItem)
      : [element('li', {class: 'hint'}, 'Nothing yet: tap a garment above.')]));
    showLengths();
  }

  $('#dress-sketch').addEventListener('click', () => station.show('sketch'));
  $('#dress-done').addEventListener('click', () => station.show('body'));

  return {
    stage: true,
    idle: true,
    async enter() {
      active = true;
      station.viewer.resetView();
      try {
        await station.loadBody();
        if (libraryScan !== station.session.scanId) {
          library = (await station.api.library(station.session.scanId)).garments;
          libraryScan = station.session.scanId;
        }
      } catch (error) {
        station.hint(error.message);
      }
      if (selected && !wardrobe.find(selected)) selected = null;
      render();
    },
    leave() {
      active = false;
      handles.show([]);
      station.lockFront(false);
      station.hint('');
    },
    garmentsChanged: render,
  };
}
