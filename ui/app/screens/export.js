// Taking the scan home (the scene as glb or OBJ, the measurements as JSON; on a phone, by a QR
// code of a download link where the station allows it), or deleting it now.
import {$, formatDuration} from '../station.js';
import {qrSvg} from '../qr_code.js';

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
  // A link that opens only this scan's downloads, for a while, shown large on its own: the
  // customer's own token never leaves the station's screen.
  const dialog = $('#share-dialog');
  $('#share-phone').addEventListener('click', failSafe(async () => {
    const scanId = id();
    const link = await station.api.shareLink(scanId);
    // The screen may have been left (walked away from, timed out) while the link was made.
    if (station.current !== 'export' || id() !== scanId) return;
    $('#share-code .qr').replaceChildren(qrSvg(link.url, 'QR code of the download link for your phone'));
    $('.share-minutes').textContent = formatDuration(link.link_seconds);
    $('.share-url').textContent = link.url;
    dialog.showModal();
  }));
  $('#share-close').addEventListener('click', () => dialog.close());
  const showSharing = (status) => { $('#phone-share').hidden = !status?.downloads?.share; };
  $('#export-back').addEventListener('click', () => station.show('body'));
  $('#export-finish').addEventListener('click', () => station.walkAway());
  return {
    stage: true,
    idle: true,
    enter() {
      station.viewer.resetView();
      showSharing(station.status);
    },
    leave: () => dialog.close(),  // a code is never left up for the next customer
    statusChanged: showSharing,
  };
}
