// Taking the scan home, which is only ever to the customer's phone: a QR code of a download link
// (POST .../share) that opens this scan's files for a while, shown large on its own, so that no
// file of a body lands in the kiosk's own browser and the customer's token never leaves the
// screen. Where the station has no download links, the screen says so. And deleting it now.
import {$, formatDuration} from '../dom.js';
import {qrSvg} from '../qr_code.js';

export function exportScreen(station) {
  const id = () => station.session.scanId;
  const failSafe = (task) => async () => {
    try { await task(); } catch (error) { station.hint(error.message); }
  };
  const dialog = $('#share-dialog');

  function showSharing(on) {
    $('#phone-share').hidden = !on;
    $('#no-share').hidden = on;
  }

  $('#share-phone').addEventListener('click', failSafe(async () => {
    const scanId = id();
    let link;
    try {
      link = await station.api.shareLink(scanId);
    } catch (error) {
      if (error.code !== 'sharing_off') throw error;
      return showSharing(false);  // the status said otherwise: the station's config changed
    }
    // The screen may have been left (walked away from, timed out) while the link was made.
    if (station.current !== 'export' || id() !== scanId) return;
    $('#share-code .qr').replaceChildren(qrSvg(link.url, 'QR code of the download link for your phone'));
    $('.share-minutes').textContent = formatDuration(link.link_seconds);
    $('.share-url').textContent = link.url;
    dialog.showModal();
  }));
  $('#share-close').addEventListener('click', () => dialog.close());
  $('#delete-data').addEventListener('click', failSafe(async () => {
    await station.api.deleteScan(id());  // its links end with it
    station.endSession();
    await station.show('welcome');
  }));
  $('#export-back').addEventListener('click', () => station.show('body'));
  $('#export-finish').addEventListener('click', () => station.walkAway());

  // A code is never left up for the next customer.
  function closeCode() {
    dialog.close();
    $('#share-code .qr').replaceChildren();
    $('.share-url').textContent = '';
  }

  return {
    stage: true,
    idle: true,
    enter() {
      station.viewer.resetView();
      showSharing(Boolean(station.status?.downloads?.share));
    },
    leave: closeCode,
    statusChanged: (status) => showSharing(Boolean(status?.downloads?.share)),
  };
}
