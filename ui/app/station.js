// The customer's app: its screens, the services they share (the API, the station's event
// stream and the customer's scan's, the customer's session, the 3D view and the garments on it),
// and moving between screens. Only one screen shows at a time; the 3D view stays alive beside
// the screens that use it.

import {StationApi} from './api.js';
import {Emitter} from './emitter.js';
import {EventStream} from './event_stream.js';
import {CustomerSession} from './customer_session.js';
import {IdleTimer} from './idle_timer.js';
import {Wardrobe} from './wardrobe.js';
import {$, formatDuration} from './dom.js';

export class Station {
  constructor(viewer, options) {
    this.api = new StationApi();
    this.events = new EventStream('/api/v1/events');  // the station's: the rig, busy or idle
    // The customer's scan's stream (opened in beginSession); screens listen here, whichever scan it is.
    this.scanEvents = new Emitter();
    this.scanStream = null;
    this.lost = new Set();  // the streams that dropped and are reconnecting
    this.session = new CustomerSession();
    this.viewer = viewer;
    this.wardrobe = new Wardrobe(this.api, viewer, () => this.screens.get(this.current)?.garmentsChanged?.());
    this.screens = new Map();
    this.current = null;
    this.status = null;
    this.figures = {};  // timings the browser tests read (window.scanstation.figures)
    this.idle = new IdleTimer({
      timeoutMs: options.idleMs, warningMs: Math.min(30000, options.idleMs / 3),
      onWarn: (on) => on ? $('#idle-warning').showModal() : $('#idle-warning').close(),
      onTick: (s) => { $('#idle-seconds').textContent = s; },
      onTimeout: () => this.walkAway(),
    });
    $('#idle-stay').addEventListener('click', () => this.idle.touch());
    for (const type of ['pointerdown', 'keydown']) window.addEventListener(type, () => this.idle.touch(), {capture: true});
    this.events.on('connection', ({connected}) => this.showConnection('station', connected));
    this.scanEvents.on('connection', ({connected}) => this.showConnection('scan', connected));
    for (const type of ['hello', 'rig', 'station']) this.events.on(type, () => this.refreshStatus());
    // The scan is gone (deleted by the staff, past its retention) or the token no longer opens
    // it: nothing is left for this screen's customer.
    this.scanEvents.on('refused', () => this.walkAway());
  }

  add(name, screen) { this.screens.set(name, screen); }

  // Screens that use the 3D view say so ({stage: true}); screens where a customer may walk
  // away arm the idle timer ({idle: true}).
  async show(name, params = {}) {
    const leaving = this.screens.get(this.current);
    leaving?.leave?.();
    this.current = name;
    const screen = this.screens.get(name);
    for (const section of document.querySelectorAll('section[data-screen]')) section.hidden = section.dataset.screen !== name;
    $('#stage').hidden = !screen.stage;
    $('#app').classList.toggle('with-stage', Boolean(screen.stage));
    if (screen.idle) this.idle.arm();
    else this.idle.disarm();
    document.body.dataset.screen = name;
    await screen.enter?.(params);
  }

  // The front view, held still (sketching, lengths): the other views' buttons go while it is.
  // Pinch and pan then come from `gestures`, the layer the finger draws on, when it has one.
  lockFront(locked, gestures = undefined) {
    this.viewer.lockFrontView(locked, gestures);
    $('.view-tools').hidden = locked;
  }

  hint(text) { $('#stage-hint').textContent = text ?? ''; }

  showConnection(stream, connected) {
    if (connected) this.lost.delete(stream);
    else this.lost.add(stream);
    const banner = $('#connection');
    banner.textContent = this.lost.size ? 'Reconnecting to the station…' : '';
    banner.classList.toggle('lost', this.lost.size > 0);
  }

  async refreshStatus() {
    try {
      this.status = await this.api.status();
      const retention = formatDuration(this.status.store?.retention_seconds ?? 86400);
      for (const node of document.querySelectorAll('#retention, .retention')) node.textContent = retention;
      this.screens.get(this.current)?.statusChanged?.(this.status);
    } catch { /* the stream's reconnection will bring us back here */ }
  }

  // A scan started: its token opens its API and its event stream.
  beginSession(scanId, token) {
    this.endSession();
    this.session.begin(scanId, token);
    this.api.token = token;
    this.scanStream = new EventStream(this.api.scanEventsPath(scanId), {headers: {Authorization: `Bearer ${token}`}, events: this.scanEvents});
    this.scanStream.open();
  }

  // The customer finished, or left the screen alone: the scan's download links end now (not at
  // the end of their lifetime, with the next customer in the booth), then the token is
  // forgotten. The scan's data stays for the retention period.
  async walkAway() {
    if (this.session.active) {
      try {
        await this.api.revokeShareLinks(this.session.scanId);
      } catch { /* the station is not answering, or has no links: they end with their lifetime */ }
    }
    this.endSession();
    await this.show('welcome');
  }

  endSession() {
    this.scanStream?.close();
    this.scanStream = null;
    this.showConnection('scan', true);
    this.session.end();
    this.api.token = null;
    this.wardrobe.clear();
    this.viewer.clear();
    this.bodyScan = null;
  }

  // The customer's body into the 3D view, once per scan.
  async loadBody() {
    const id = this.session.scanId;
    if (this.bodyScan === id) return;
    await this.viewer.setBody(await this.api.bodyGlb(id));
    await this.wardrobe.load(id);
    this.bodyScan = id;
  }
}
