// Starts the customer's UI: the 3D view, the screens, the station's event stream. Nothing of an
// earlier customer is found here: a page (re)loaded starts at the welcome screen. ?idle=SECONDS
// sets how long a screen may be left alone (the tests use a short one). The staff's screen is a
// page of its own (/staff, staff_main.js).

import {BodyViewer} from './viewer/body_viewer.js';
import {Station} from './station.js';
import {$} from './dom.js';
import {welcomeScreen} from './screens/welcome.js';
import {consentScreen} from './screens/consent.js';
import {scanScreen} from './screens/scan.js';
import {bodyScreen} from './screens/body.js';
import {dressScreen} from './screens/dress.js';
import {sketchScreen} from './screens/sketch.js';
import {exportScreen} from './screens/export.js';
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

// For the browser tests and for service engineers at the console.
window.scanstation = station;

station.events.open();
await station.refreshStatus();
await station.show('welcome');
station.figures.readyMs = performance.now();  // since the page's navigation began
document.body.dataset.ready = 'true';
