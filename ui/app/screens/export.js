// Taking the scan home (the scene as glb or OBJ, the measurements as JSON), or deleting it now.
import {$} from '../station.js';

function save(blob, name) {
  const link = document.createElement('a');
  link.href = URL.createObjectURL(blob);
  link.download = name;
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 10000);
}

export function exportScreen(station) {
  const id = () => station.session.scanId;
  const failSafe = (task) => async () => {
    try { await task(); } catch (error) { station.hint(error.message); }
  };
  $('#download-glb').addEventListener('click', failSafe(async () => save(await station.api.download(id(), 'scene.glb'), 'scene.glb')));
  $('#download-obj').addEventListener('click', failSafe(async () => {
    save(await station.api.download(id(), 'scene.obj'), 'scene.obj');
    save(await station.api.download(id(), 'scene.mtl'), 'scene.mtl');
  }));
  $('#download-measurements').addEventListener('click', failSafe(async () =>
    save(new Blob([JSON.stringify(await station.api.measurements(id()), null, 2)], {type: 'application/json'}), 'measurements.json')));
  $('#delete-data').addEventListener('click', failSafe(async () => {
    await station.api.deleteScan(id());
    station.endSession();
    await station.show('welcome');
  }));
  $('#export-back').addEventListener('click', () => station.show('body'));
  $('#export-finish').addEventListener('click', () => station.walkAway());
  return {stage: true, idle: true, enter: () => station.viewer.resetView()};
}
