// Starts the station's UI: the 3D view, the screens, the event stream, and the customer's session
// where a reload left it. ?idle=SECONDS sets how long a screen may be left alone (the tests use a
// short one).

import {BodyViewer} from './viewer/body_viewer.js';
import {Station, $} from './station.js';
import {welcomeScreen} from './screens/welcome.js';
import {consentScreen} from './screens/consent.js';
import {scanScreen} from './screens/scan.js';
import {bodyScreen} from './screens/body.js';
import {dressScreen} from './screens/dress.js';
import {sketchScreen} from './screens/sketch.js';
import {exportScreen} from './screens/export.js';
import {operatorScreen} from './screens/operator.js';
import {stageTools} from './screens/stage_tools.js';

const parameters = new URLSearchParams(location.search);
const idleMs = 1000 * Number(parameters.get('idle') ?? 120);

const viewer = new BodyViewer($('#viewer'));
const station = new Station(viewer, {idleMs});
stageTools(station);
station.add('welcome', welcomeScreen(station));
station.add('consent', consentScreen(station));
station.add('scan', scanScreen(station));
station.add('body', bodyScreen(station));
station.add('dress', dressScreen(station));
station.add('sketch', sketchScreen(station));
station.add('export', exportScreen(station));
station.add('operator', operatorScreen(station));
$('#operator-open').addEventListener('click', () => station.show('operator'));

// For the browser tests and for service engineers at the console.
window.scanstation = station;

station.events.open();
await station.refreshStatus();
if (station.session.active) {
  station.api.token = station.session.token;
  await station.show('scan', {resume: true});
} else {
  await station.show('welcome');
}
station.figures.readyMs = performance.now();  // since the page's navigation began
document.body.dataset.ready = 'true';
