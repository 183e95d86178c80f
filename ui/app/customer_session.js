// The customer's scan on this screen: its id and the token that opens it. Held in memory only,
// never in the browser's storage: nothing of a customer outlives the page, so a reload (or a
// kiosk browser that restarts) starts at the welcome screen, and the scan on the station follows
// its retention rule. Forgotten when they finish, delete, or walk away.

export class CustomerSession {
  constructor() {
    this.scanId = null;
    this.token = null;
  }

  get active() { return this.scanId !== null; }

  begin(scanId, token) {
    this.scanId = scanId;
    this.token = token;
  }

  end() {
    this.scanId = this.token = null;
  }
}
