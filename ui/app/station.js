// The app: its screens, the services they share (the API, the event stream, the customer's
// session, the 3D view and the garments on it), and moving between screens. Only one screen
// shows at a time; the 3D view stays alive beside the screens that use it.

import {StationApi} from './api.js';
import {EventStream} from './event_stream.js';
import {CustomerSession} from './customer_session.js';
import {IdleTimer} from './idle_timer.js';
import {Wardrobe} from './wardrobe.js';

export const $ = (selector, root = document) => root.querySelector(selector);
export const $$ = (selector, root = document) => [...root.querySelectorAll(selector)];

export function element(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key.startsWith('on')) node.addEventListener(key.slice(2), value);
    else if (value !== false && value !== null && value !== undefined) node.setAttribute(key, value === true ? '' : value);
  }
  node.append(...children);
  return node;
}

export function formatDuration(seconds) {
  if (seconds % 86400 === 0) return seconds === 86400 ? '24 hours' : `${seconds / 86400} days`;
  if (seconds % 3600 === 0) return seconds === 3600 ? '1 hour' : `${seconds / 3600} hours`;
  const minutes = Math.max(1, Math.round(seconds / 60));
  return minutes === 1 ? '1 minute' : `${minutes} minutes`;
}

export class Station {
  constructor(viewer, options) {
    this.api = new StationApi();
    this.events = new EventStream();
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
    this.events.on('connection', ({connected}) => this.showConnection(connected));
    this.events.on('hello', () => this.refreshStatus());
    this.events.on('rig', () => this.refreshStatus());
    this.events.on('scan', () => this.refreshStatus());
  }

  add(name, screen) { this.screens.set(name, screen); }

  // Screens that use the 3D view say so ({stage: true}); screens where a customer may walk
  // away arm the idle timer ({idle: true}).
  async show(name, params = {}) {
    const leaving = this.screens.get(this.current);
    leaving?.leave?.();
    this.previous = this.current;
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

  showConnection(connected) {
    const banner = $('#connection');
    banner.textContent = connected ? '' : 'Reconnecting to the station…';
    banner.classList.toggle('lost', !connected);
  }

  async refreshStatus() {
    try {
      this.status = await this.api.status();
      const retention = formatDuration(this.status.store?.retention_seconds ?? 86400);
      for (const node of document.querySelectorAll('#retention, .retention')) node.textContent = retention;
      this.screens.get(this.current)?.statusChanged?.(this.status);
    } catch { /* the stream's reconnection will bring us back here */ }
  }

  // The customer's scan is over on this screen: its data stays for the retention period.
  walkAway() {
    this.endSession();
    this.show('welcome');
  }

  endSession() {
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
