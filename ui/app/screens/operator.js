// The staff's screen (its own page, /staff): behind the operator's token, the rig and each
// head's health, the interlock, whether a scan runs, the retention period, recent scans, a test
// scan of the rig (its frames kept where the operator asks, for a look at them), deleting every
// scan at once, and the audit log. The token is held in memory only, while the panel is open:
// Lock, or the page left alone for `idleMs`, forgets it and clears what the panel showed.
import {$, element, formatDuration} from '../dom.js';
import {IdleTimer} from '../idle_timer.js';

const kRunning = new Set(['consent_given', 'capturing', 'processing']);
const kScansShown = 12;
const kAuditShown = 20;
const kPanelTables = ['#op-heads', '#op-scans', '#op-audit'];

const cells = (...texts) => element('tr', {}, ...texts.map((text) => element('td', {}, text ?? '')));

// api: a StationApi of the staff page's own (its token is the operator's); events: the station's
// public event stream.
export function operatorScreen({api, events, idleMs}) {
  let status = null;
  const say = (text) => { $('#op-message').textContent = text; };
  const idle = new IdleTimer({timeoutMs: idleMs, warningMs: 0, onWarn() {}, onTick() {}, onTimeout: lock});
  for (const type of ['pointerdown', 'keydown']) window.addEventListener(type, () => idle.touch(), {capture: true});

  function showStatus() {
    if (!api.token || !status) return;
    const {rig} = status;
    $('#op-rig').textContent = `${rig.name} (${rig.backend}), ${rig.heads_connected} of ${rig.heads.length} heads connected`;
    $('#op-interlock').textContent = rig.interlock_open ? 'OPEN: capture is blocked' : 'closed';
    $('#op-station').textContent = status.station?.state === 'busy' ? 'busy: a scan is running' : 'idle';
    $('#op-retention').textContent = formatDuration(status.store?.retention_seconds ?? 86400);
    $('#op-versions').textContent = `scanstation ${status.versions.scanstation}, API ${status.versions.api}`;
    $('#op-heads').replaceChildren(...rig.heads.map((h) => element('tr', {class: h.connected ? '' : 'fault'},
      element('td', {}, h.id), element('td', {}, h.serial), element('td', {}, h.connected ? h.status : `disconnected: ${h.status}`))));
  }

  async function showScans() {
    const {scans} = await api.operatorScans();
    const running = scans.find((s) => kRunning.has(s.state));
    $('#op-current').textContent = running ? `${running.id} (${running.kind}): ${running.state}` : 'none';
    $('#op-scans').replaceChildren(...scans.slice(0, kScansShown).map((s) =>
      cells(s.id, s.kind, s.state + (s.failure ? `: ${s.failure}` : ''), new Date(s.created_at).toLocaleString())));
  }

  // Newest first.
  async function showAudit() {
    const {entries} = await api.operatorAudit();
    $('#op-audit').replaceChildren(...entries.slice(-kAuditShown).reverse().map((e) =>
      cells(new Date(e.at).toLocaleString(), e.actor, e.action, e.scan, e.detail)));
  }

  async function refresh() {
    try {
      status = await api.status();
    } catch (error) {
      return say(error.message);
    }
    if (!api.token) return;
    showStatus();
    try {
      await Promise.all([showScans(), showAudit()]);
    } catch (error) {
      say(error.message);
    }
  }

  async function login(token) {
    api.token = token;
    $('#operator-token').value = '';
    try {
      await showScans();  // the token's check: the list is the operator's only
    } catch (error) {
      api.token = null;
      $('#operator-error').textContent = error.status === 401 || error.status === 403 ? 'That token is not the operator\'s.' : error.message;
      return;
    }
    $('#operator-error').textContent = '';
    $('#operator-login').hidden = true;
    $('#operator-panel').hidden = $('#op-lock').hidden = false;
    idle.arm();
    await refresh();
  }

  // The token forgotten, and what it opened cleared: the next person at the desk sees nothing.
  function lock() {
    api.token = null;
    idle.disarm();
    $('#op-confirm-delete').close();
    for (const table of kPanelTables) $(table).replaceChildren();
    $('#op-current').textContent = 'none';
    say('');
    $('#operator-login').hidden = false;
    $('#operator-panel').hidden = $('#op-lock').hidden = true;
  }

  $('#operator-login').addEventListener('submit', (event) => {
    event.preventDefault();
    login($('#operator-token').value);
  });
  $('#op-lock').addEventListener('click', lock);
  $('#op-test-scan').addEventListener('click', async () => {
    const keep = $('#op-keep-frames');
    try {
      const {scan} = await api.operatorTestScan(keep.checked);
      say(`Test scan ${scan.id} started${keep.checked ? '; its frames are kept' : ''}.`);
      keep.checked = false;  // keeping frames is asked for one scan at a time
    } catch (error) {
      say(error.message);
    }
  });
  $('#op-delete-all').addEventListener('click', () => $('#op-confirm-delete').showModal());
  $('#op-delete-keep').addEventListener('click', () => $('#op-confirm-delete').close());
  $('#op-delete-confirm').addEventListener('click', async () => {
    $('#op-confirm-delete').close();
    try {
      const {deleted} = await api.operatorDeleteAllScans();
      say(`Deleted ${deleted} ${deleted === 1 ? 'scan' : 'scans'}.`);
    } catch (error) {
      say(error.message);
    }
    refresh();
  });
  // The station's events: its rig, and a scan starting or ending (whose own events are its own).
  for (const type of ['hello', 'rig', 'station']) events.on(type, refresh);

  return {refresh};
}
