// The customer's body: the 3D view and the measurements card, and the ways on from here.
import {$, element} from '../dom.js';

// The card's rows: what a shopper or a tailor asks for first, in centimetres.
const kRows = [
  ['Height', (m) => m.stature?.value],
  ['Chest', (m) => m.girths?.chest?.value],
  ['Waist', (m) => m.girths?.waist?.value],
  ['Hips', (m) => m.girths?.hip?.value],
  ['Neck', (m) => m.girths?.neck?.value],
  ['Inside leg', (m) => m.lengths?.inseam?.value],
  ['Shoulder width', (m) => m.lengths?.shoulder_width?.value],
  ['Arm length', (m) => m.lengths?.left_arm_length?.value],
  ['Thigh', (m) => m.girths?.left_thigh?.value],
  ['Upper arm', (m) => m.girths?.left_upper_arm?.value],
];

export function measurementRows(measurements) {
  return kRows.map(([name, pick]) => [name, pick(measurements)])
    .filter(([, mm]) => Number.isFinite(mm))
    .map(([name, mm]) => [name, `${(mm / 10).toFixed(1)} cm`]);
}

export function bodyScreen(station) {
  $('#body-dress').addEventListener('click', () => station.show('dress'));
  $('#body-sketch').addEventListener('click', () => station.show('sketch'));
  $('#body-export').addEventListener('click', () => station.show('export'));
  return {
    stage: true,
    idle: true,
    async enter() {
      station.lockFront(false);
      station.hint('Drag to turn, pinch to zoom, two fingers to move.');
      try {
        await station.loadBody();
        const measurements = await station.api.measurements(station.session.scanId);
        $('#measurements').replaceChildren(...measurementRows(measurements).map(([name, value]) =>
          element('tr', {}, element('td', {}, name), element('td', {}, value))));
      } catch (error) {
        station.hint(error.message);
      }
    },
    leave() { station.hint(''); },
  };
}
