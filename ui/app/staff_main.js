// Starts the staff's page (/staff, staff.html): the operator screen, with an API of its own whose
// token is the operator's (held in memory only), and the station's public event stream.
// ?idle=SECONDS sets how long the open panel may be left alone before it locks (5 minutes).

import {StationApi} from './api.js';
import {EventStream} from './event_stream.js';
import {$} from './dom.js';
import {operatorScreen} from './screens/operator.js';

const idleMs = 1000 * Number(new URLSearchParams(location.search).get('idle') ?? 300);
const events = new EventStream('/api/v1/events');
const screen = operatorScreen({api: new StationApi(), events, idleMs});
events.on('connection', ({connected}) => {
  const banner = $('#connection');
  banner.textContent = connected ? '' : 'Reconnecting to the station…';
  banner.classList.toggle('lost', !connected);
});
events.open();
await screen.refresh();
document.body.dataset.ready = 'true';
