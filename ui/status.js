// Shows GET /api/v1/status and keeps it current: the status is fetched again on every event
// of the stream (GET /api/v1/events), and every few seconds while the stream is down.
'use strict';

const kMaxEvents = 50;

function text(id, value, className) {
  const element = document.getElementById(id);
  element.textContent = value;
  if (className !== undefined) element.className = className;
}

function showStatus(status) {
  text('station-state', status.station.state);
  text('rig-name', `${status.rig.name} (${status.rig.backend}), ${status.rig.heads_connected} of ` +
       `${status.rig.heads.length} heads connected`);
  text('interlock', status.rig.interlock_open ? 'open: projectors off' : 'closed',
       status.rig.interlock_open ? 'bad' : 'ok');
  const scan = status.current_scan;
  text('current-scan', scan ? `${scan.id}: ${scan.state}, ${scan.stage} ${Math.round(100 * scan.progress)} %`
                            : 'none');
  text('versions', `scanstation ${status.versions.scanstation}, API ${status.versions.api}`);
  const rows = status.rig.heads.map((head) => {
    const row = document.createElement('tr');
    for (const value of [head.id, head.serial, head.connected ? 'yes' : 'no', head.status]) {
      const cell = document.createElement('td');
      cell.textContent = value;
      row.appendChild(cell);
    }
    row.className = head.connected ? '' : 'bad';
    return row;
  });
  document.getElementById('heads').replaceChildren(...rows);
}

async function refresh() {
  try {
    const response = await fetch('/api/v1/status');
    if (!response.ok) throw new Error(`status ${response.status}`);
    showStatus(await response.json());
  } catch (error) {
    text('connection', `cannot reach the daemon: ${error.message}`, 'bad');
  }
}

function addEvent(type, data) {
  const list = document.getElementById('events');
  const item = document.createElement('li');
  item.textContent = `${new Date().toLocaleTimeString()} ${type} ${data}`;
  list.prepend(item);
  while (list.children.length > kMaxEvents) list.lastChild.remove();
}

function listen() {
  const stream = new EventSource('/api/v1/events');
  stream.addEventListener('hello', () => {
    text('connection', 'connected', 'ok');
    refresh();
  });
  for (const type of ['scan', 'progress', 'rig']) {
    stream.addEventListener(type, (event) => {
      addEvent(type, event.data);
      refresh();
    });
  }
  stream.onerror = () => text('connection', 'event stream lost: reconnecting…', 'bad');
}

refresh();
listen();
