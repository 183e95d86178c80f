// The customer's scan on this screen: its id and the token that opens it. Kept in the tab's
// sessionStorage so that a reload (or a daemon restart that the page rides through) finds the
// customer where they were; forgotten when they finish, delete, or walk away.

const kKey = 'scanstation.session';

export class CustomerSession {
  constructor(storage = globalThis.sessionStorage) {
    this.storage = storage;
    const saved = this.read();
    this.scanId = saved?.scanId ?? null;
    this.token = saved?.token ?? null;
  }

  read() {
    try { return JSON.parse(this.storage.getItem(kKey)); } catch { return null; }
  }

  get active() { return this.scanId !== null; }

  begin(scanId, token) {
    this.scanId = scanId;
    this.token = token;
    this.storage.setItem(kKey, JSON.stringify({scanId, token}));
  }

  end() {
    this.scanId = this.token = null;
    this.storage.removeItem(kKey);
  }
}
