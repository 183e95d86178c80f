// The scan: how to stand, then the capture live (each camera head, each stage, from the scan's
// own event stream), and what to do when it stops: the door opened (the interlock), a head
// failed, or processing failed. While another scan runs (a staff's test scan), it waits.
import {$, $$, element} from '../dom.js';

// What a customer is told for a failure, from the daemon's reason.
export function explainFailure(reason) {
  if (/interlock|door|emergency/i.test(reason))
    return {title: 'The door opened, so the scan stopped',
            text: 'Nothing was kept. Close the door, stand on the marks and try again.'};
  if (/head|camera|frame|timeout|disconnect/i.test(reason))
    return {title: 'A camera stopped working',
            text: 'Please try again. If it happens again, ask a member of staff: the station needs a check.'};
  if (/shut down|restart/i.test(reason))
    return {title: 'The station restarted during your scan', text: 'Please try again.'};
  return {title: 'Your 3D body could not be made', text: 'Please try again, standing still with your arms a little away from your sides.'};
}

// The daemon's stages on the customer's three bars (making the glb is part of making the body).
const kStageOrder = ['capture', 'process', 'body', 'export'];
const kBars = {capture: ['capture'], process: ['process'], body: ['body', 'export']};

export function stageBar(bar, scan) {
  if (!scan || scan.state === 'consent_given') return 0;
  if (scan.state === 'ready') return 1;
  const at = kStageOrder.indexOf(scan.stage);
  const first = kStageOrder.indexOf(kBars[bar][0]), last = kStageOrder.indexOf(kBars[bar].at(-1));
  if (at > last) return 1;
  if (at < first) return 0;
  return (at - first + scan.progress) / kBars[bar].length;
}

export function scanScreen(station) {
  const go = $('#scan-go'), retry = $('#scan-retry'), cancel = $('#scan-cancel');
  let scan = null;
  let active = false;
  // Heads that reported a fault during this scan: a status fetched later may show them connected
  // again (the rig reopens for the next scan), but this scan's customer must see which failed.
  const faulted = new Set();

  function heads() {
    const list = $('#heads');
    list.replaceChildren(...(station.status?.rig.heads ?? []).map((head) =>
      element('li', {'data-head': head.id, class: head.connected && !faulted.has(head.id) ? '' : 'fault'}, head.id)));
    showHeads();
  }

  // The groups of heads fire in turn: those of the groups done are done, the next group's are
  // capturing. (The status lists the groups, in the order they fire.)
  function showHeads() {
    const groups = station.status?.rig.groups ?? [];
    const capturing = scan?.state === 'capturing';
    const done = scan && scan.state !== 'capturing' && scan.state !== 'consent_given' ? groups.length
      : capturing ? Math.round(scan.progress * groups.length) : 0;
    groups.forEach((group, g) => {
      for (const id of group) {
        const item = $(`#heads [data-head="${id}"]`);
        if (!item || item.classList.contains('fault')) continue;
        item.classList.toggle('done', g < done);
        item.classList.toggle('capturing', capturing && g === done);
      }
    });
  }

  // The station runs one scan at a time: "I'm ready" waits while a scan that is not this
  // customer's runs.
  function showBusy() {
    const ours = scan && ['consent_given', 'capturing', 'processing'].includes(scan.state);
    const busy = station.status?.station?.state === 'busy' && !ours;
    go.disabled = retry.disabled = busy;
    $('#scan-busy').hidden = !busy;
  }

  function showStages() {
    for (const item of $$('.stages li')) item.querySelector('progress').value = stageBar(item.dataset.stage, scan);
    if (scan?.state === 'capturing') $('#scan-title').textContent = 'Hold still…';
    else if (scan?.state === 'processing') $('#scan-title').textContent = 'You can relax now: making your 3D body';
    else if (!scan) $('#scan-title').textContent = 'Stand like this';
  }

  function problem(reason) {
    const {title, text} = explainFailure(reason);
    $('#scan-problem-title').textContent = title;
    $('#scan-problem-text').textContent = text;
    $('#scan-problem-detail').textContent = reason;
    $('#scan-problem').hidden = false;
    $('[data-screen="scan"]').classList.add('stopped');
    $('#scan-title').textContent = 'The scan stopped';
    retry.hidden = false;
    cancel.hidden = false;
    go.hidden = true;
    station.idle.arm();
  }

  function update(next) {
    // A deletion (by the staff) is not a stage: once the daemon refuses the scan's stream, station.js ends the session.
    if (!active || next.id !== station.session.scanId || next.state === 'deleted') return;
    scan = next;
    showStages();
    showHeads();
    showBusy();
    if (scan.state === 'ready') station.show('body');
    else if (scan.state === 'failed') problem(scan.failure ?? 'failed');
  }

  async function catchUp() {
    if (!active || !station.session.active) return;
    try {
      update(await station.api.scan(station.session.scanId));
    } catch (error) {
      // Gone (deleted, or past its retention) or no longer this token's: a new customer's start.
      if (error.status === 404 || error.status === 401 || error.status === 403) station.walkAway();
      else problem(error.message);
    }
  }

  async function start() {
    go.hidden = retry.hidden = cancel.hidden = true;
    faulted.clear();
    $('#scan-problem').hidden = true;
    $('[data-screen="scan"]').classList.remove('stopped');
    scan = null;
    heads();
    try {
      const started = await station.api.startScan($('[data-screen="consent"]').dataset.consentVersion);
      station.beginSession(started.scan.id, started.token);
      station.idle.disarm();  // nobody walks away mid-scan; the idle wait starts again after it
      update(started.scan);
    } catch (error) {
      problem(error.message);
    }
  }

  go.addEventListener('click', start);
  retry.addEventListener('click', start);
  cancel.addEventListener('click', () => station.show('welcome'));
  station.scanEvents.on('scan', update);
  station.scanEvents.on('progress', update);
  station.scanEvents.on('hello', catchUp);  // on each (re)connection: what was missed
  station.events.on('rig', (event) => {
    if (!active) return;
    if (event.kind === 'interlock-opened' && scan?.state === 'capturing') problem('interlock opened: the booth door');
    if (event.fault && event.head) {
      faulted.add(event.head);
      $(`#heads [data-head="${event.head}"]`)?.classList.add('fault');
    }
  });

  return {
    idle: true,
    enter() {
      active = true;
      scan = null;
      faulted.clear();
      $('#scan-problem').hidden = true;
      $('[data-screen="scan"]').classList.remove('stopped');
      go.hidden = cancel.hidden = false;
      retry.hidden = true;
      heads();
      showStages();
      showBusy();
    },
    leave() { active = false; },
    statusChanged() {
      if (!scan || scan.state === 'consent_given') heads();
      showBusy();
    },
  };
}
