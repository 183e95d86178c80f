// The staff's screen, behind the operator token: the rig and each head's health, the interlock,
// recent scans, the retention period, and a test scan of the rig. The token is held only while
// the screen is open; closing it returns to the customer's flow where it was.
import {$, element, formatDuration} from '../station.js';
import {StationApi} from '../api.js';

export function operatorScreen(station) {
  const api = new StationApi();  // its own token: the customer's session keeps theirs
  let back = 'welcome';
  let open = false;

  function showStatus(status) {
    if (!open || !status) return;
    const {rig} = status;
    $('#op-rig').textContent = `${rig.name} (${rig.backend}), ${rig.heads_connected} of ${rig.heads.length} heads connected`;
    $('#op-interlock').textContent = rig.interlock_open ? 'OPEN: capture is blocked' : 'closed';
    const scan = status.current_scan;
    $('#op-current').textContent = scan ? `${scan.id} (${scan.kind}): ${scan.state} ${scan.stage} ${Math.round(100 * scan.progress)} %` : 'none';
    $('#op-retention').textContent = formatDuration(status.store?.retention_seconds ?? 86400);
    $('#op-versions').textContent = `scanstation ${status.versions.scanstation}, API ${status.versions.api}`;
    $('#op-heads').replaceChildren(...rig.heads.map((h) => element('tr', {class: h.connected ? '' : 'fault'},
      element('td', {}, h.id), element('td', {}, h.serial), element('td', {}, h.connected ? h.status : `disconnected: ${h.status}`))));
  }

  async function showScans() {
    const {scans} = await api.operatorScans();
    $('#op-scans').replaceChildren(...scans.slice(0, 12).map((s) => element('tr', {},
      element('td', {}, s.id), element('td', {}, s.kind), element('td', {}, s.state + (s.failure ? `: ${s.failure}` : '')),
      element('td', {}, new Date(s.created_at).toLocaleString()))));
  }

  async function login(token) {
    api.token = token;
    try {
      await showScans();
    } catch (error) {
      api.token = null;
      $('#operator-error').textContent = error.status === 401 || error.status === 403 ? 'That token is not the operator\'s.' : error.message;
      return;
    }
    $('#operator-error').textContent = '';
    $('#operator-login').hidden = true;
    $('#operator-panel').hidden = false;
    showStatus(station.status);
  }

  $('#operator-login').addEventListener('submit', (event) => {
    event.preventDefault();
    login($('#operator-token').value);
  });
  $('#op-test-scan').addEventListener('click', async () => {
    try {
      const {scan} = await api.operatorTestScan();
      $('#op-message').textContent = `Test scan ${scan.id} started.`;
    } catch (error) {
      $('#op-message').textContent = error.message;
    }
  });
  $('#op-close').addEventListener('click', () => station.show(back, {resume: station.session.active}));
  station.events.on('scan', () => { if (open && api.token) showScans().catch(() => {}); });

  return {
    enter() {
      back = station.previous ?? 'welcome';
      open = true;
    },
    leave() {
      open = false;
      api.token = null;
      $('#operator-token').value = '';
      $('#operator-login').hidden = false;
      $('#operator-panel').hidden = true;
      $('#op-message').textContent = '';
    },
    statusChanged: showStatus,
  };
}
