// One of the daemon's Server-Sent Events streams: the station's (GET /api/v1/events: hello, rig,
// station) or a scan's (GET /api/v1/scans/{id}/events with its token: hello, scan, progress,
// garment). It is read with fetch() because EventSource cannot send an Authorization header, and
// does what EventSource would: parses the stream (sse_parser.js) and, after a drop, reconnects
// with the Last-Event-ID it saw, after the delay the stream asked for (retry:). On top, what the
// UI needs: one callback per event type with its data parsed, and the connection's state
// ('connection' {connected}: connected once the stream's hello came, lost when it drops), so a
// screen can say "reconnecting" while the daemon restarts and fetch what it missed once it is
// back. A stream the daemon refuses for good (the scan is gone, or the token does not open it)
// stops trying and says so ('refused' {status, message}).

import {Emitter} from './emitter.js';
import {SseParser} from './sse_parser.js';

const kRefusals = new Set([401, 403, 404, 410]);

async function errorMessage(response) {
  try {
    return (await response.json()).error.message;
  } catch {
    return `${response.url}: ${response.status}`;
  }
}

export class EventStream {
  // headers: sent with every request (Authorization). events: where the events go; a page that
  // follows whichever scan is current gives the streams of successive scans one Emitter.
  constructor(url, {headers = {}, events = new Emitter()} = {}) {
    this.url = url;
    this.headers = headers;
    this.events = events;
    this.parser = new SseParser();
    this.connected = false;
    this.connection = null;  // the AbortController of this stream's current request; null when closed
    this.retryTimer = null;
  }

  on(type, handler) { return this.events.on(type, handler); }

  open() {
    this.close();
    this.connect();
  }

  // A stream closed on purpose is not a lost one: nothing is reported.
  close() {
    clearTimeout(this.retryTimer);
    this.connection?.abort();
    this.connection = null;
    this.connected = false;
  }

  async connect() {
    const connection = this.connection = new AbortController();
    const current = () => this.connection === connection;
    const headers = {Accept: 'text/event-stream', ...this.headers};
    if (this.parser.lastEventId) headers['Last-Event-ID'] = this.parser.lastEventId;
    try {
      const response = await fetch(this.url, {headers, cache: 'no-store', signal: connection.signal});
      if (kRefusals.has(response.status)) return this.refused(response, current);
      if (response.ok && /^text\/event-stream/.test(response.headers.get('Content-Type') ?? '')) await this.read(response.body, current);
    } catch { /* dropped, or no answer at all (the daemon restarting): reconnect below */ }
    if (!current()) return;
    this.parser.resetEvent();
    this.setConnected(false);
    this.retryTimer = setTimeout(() => { if (current()) this.connect(); }, this.parser.retryMs);
  }

  async refused(response, current) {
    const message = await errorMessage(response);
    if (!current()) return;
    this.close();
    this.events.emit('refused', {status: response.status, message});
  }

  async read(body, current) {
    const reader = body.getReader();
    const decoder = new TextDecoder();
    for (;;) {
      const {value, done} = await reader.read();
      if (done) return;
      for (const event of this.parser.feed(decoder.decode(value, {stream: true}))) {
        if (!current()) return;  // a handler closed it
        this.dispatch(event);
      }
    }
  }

  dispatch({type, data}) {
    let parsed;
    try { parsed = JSON.parse(data); } catch { return; }  // a malformed event is dropped, never thrown
    // 'hello' comes first on every (re)connection: the moment to catch up on what was missed.
    if (type === 'hello') this.setConnected(true);
    this.events.emit(type, parsed);
  }

  setConnected(connected) {
    if (connected === this.connected) return;
    this.connected = connected;
    this.events.emit('connection', {connected});
  }
}
