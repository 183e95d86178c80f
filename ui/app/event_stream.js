// The daemon's event stream (GET /api/v1/events, Server-Sent Events). EventSource reconnects by
// itself (the daemon asks for retry: 2000) and resumes with Last-Event-ID; this adds what the UI
// needs on top: one callback per event type, and the connection's state, so a screen can say
// "reconnecting" while the daemon restarts and fetch what it missed once it is back.

const kEventTypes = ['hello', 'scan', 'progress', 'rig', 'garment'];

export class EventStream {
  constructor(url = '/api/v1/events') {
    this.url = url;
    this.handlers = new Map();
    this.connected = false;
    this.source = null;
  }

  on(type, handler) {
    if (!this.handlers.has(type)) this.handlers.set(type, new Set());
    this.handlers.get(type).add(handler);
    return () => this.handlers.get(type).delete(handler);
  }

  emit(type, data) {
    for (const handler of this.handlers.get(type) ?? []) handler(data);
  }

  open() {
    this.source = new EventSource(this.url);
    for (const type of kEventTypes)
      this.source.addEventListener(type, (event) => {
        let data = null;
        try { data = JSON.parse(event.data); } catch { return; }  // a malformed event is dropped, never thrown
        this.emit(type, data);
      });
    // 'hello' comes first on every (re)connection: the moment to catch up on what was missed.
    this.on('hello', () => this.setConnected(true));
    this.source.addEventListener('error', () => {
      this.setConnected(false);
      // EventSource gives up for good when an answer is not a stream (a daemon half up): start again.
      if (this.source.readyState === EventSource.CLOSED) this.reopenLater();
    });
  }

  reopenLater() {
    this.source.close();
    setTimeout(() => { if (this.source?.readyState === EventSource.CLOSED) this.open(); }, 2000);
  }

  setConnected(connected) {
    if (connected === this.connected) return;
    this.connected = connected;
    this.emit('connection', {connected});
  }

  close() {
    this.source?.close();
    this.source = null;
    this.setConnected(false);
  }
}
