// The station's HTTP API v1 (docs/api/openapi.json) as the UI uses it. Every failure becomes an
// ApiError whose message a person can read: the daemon's own {"error": {"code", "message"}}, or
// what went wrong on the way (the station not answering). A body goes as JSON, always labelled
// so (the daemon refuses others with 415); nothing is kept in the browser's HTTP cache
// (cache: 'no-store'), so no customer's body or measurements stay on the kiosk's disk.

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;  // 0 when the station did not answer at all
    this.code = code;
  }
}

export class StationApi {
  constructor(base = '') {
    this.base = base;
    this.token = null;  // the customer's token for their scan, or the operator's; held only here, in memory
    this.daemonTimes = new Map();  // 'METHOD path' -> ms the daemon took over its latest answer
  }

  async request(method, path, body) {
    const headers = {};
    if (this.token) headers.Authorization = `Bearer ${this.token}`;
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    let response;
    try {
      response = await fetch(this.base + path, {method, headers, cache: 'no-store',
                                                body: body === undefined ? undefined : JSON.stringify(body)});
    } catch {
      throw new ApiError(0, 'unreachable', 'The station is not answering. It may be restarting; trying again in a moment.');
    }
    const timing = /handler;dur=([\d.]+)/.exec(response.headers.get('Server-Timing') ?? '');
    if (timing) {
      if (this.daemonTimes.size >= 256) this.daemonTimes.clear();  // paths name garments: a day of them adds up
      this.daemonTimes.set(`${method} ${path}`, Number(timing[1]));
    }
    if (response.ok) return response;
    let code = `http_${response.status}`;
    let message = `${method} ${path} failed (${response.status})`;
    try {
      const error = (await response.json()).error;
      if (error) ({code, message} = error);
    } catch { /* not JSON: keep the status line */ }
    throw new ApiError(response.status, code, message);
  }

  // What the daemon itself took over its latest answer to METHOD path (its Server-Timing header),
  // in ms; null before any.
  daemonMs(method, path) { return this.daemonTimes.get(`${method} ${path}`) ?? null; }

  async json(method, path, body) {
    return (await this.request(method, path, body)).json();
  }

  async bytes(path) {
    return (await this.request('GET', path)).arrayBuffer();
  }

  status() { return this.json('GET', '/api/v1/status'); }
  // consentVersion: the version of the consent text the customer agreed to (index.html's).
  startScan(consentVersion) { return this.json('POST', '/api/v1/scans', {consent: true, consent_version: consentVersion}); }
  scanEventsPath(id) { return `/api/v1/scans/${id}/events`; }
  scan(id) { return this.json('GET', `/api/v1/scans/${id}`); }
  deleteScan(id) { return this.json('DELETE', `/api/v1/scans/${id}`); }
  measurements(id) { return this.json('GET', `/api/v1/scans/${id}/measurements`); }
  bodyGlb(id) { return this.bytes(`/api/v1/scans/${id}/body.glb`); }
  library(scanId) { return this.json('GET', `/api/v1/garments?scan=${encodeURIComponent(scanId)}`); }
  garmentsPath(scanId) { return `/api/v1/scans/${scanId}/garments`; }
  garments(scanId) { return this.json('GET', this.garmentsPath(scanId)); }
  garment(scanId, gid) { return this.json('GET', `/api/v1/scans/${scanId}/garments/${gid}`); }
  addGarment(scanId, request) { return this.json('POST', this.garmentsPath(scanId), request); }
  changeGarment(scanId, gid, change) { return this.json('PATCH', `/api/v1/scans/${scanId}/garments/${gid}`, change); }
  removeGarment(scanId, gid) { return this.json('DELETE', `/api/v1/scans/${scanId}/garments/${gid}`); }
  garmentGlb(scanId, gid) { return this.bytes(`/api/v1/scans/${scanId}/garments/${gid}.glb`); }

  // Download links for the customer's phone: {url, expires_at_ms, link_seconds}; revoking ends
  // every link of the scan ({revoked: N}).
  shareLink(scanId) { return this.json('POST', `/api/v1/scans/${scanId}/share`, {}); }
  revokeShareLinks(scanId) { return this.json('DELETE', `/api/v1/scans/${scanId}/share`); }

  operatorScans() { return this.json('GET', '/api/v1/operator/scans'); }
  operatorDeleteAllScans() { return this.json('DELETE', '/api/v1/operator/scans'); }
  operatorTestScan(keepFrames) { return this.json('POST', '/api/v1/operator/test-scan', {keep_frames: keepFrames}); }
  operatorAudit() { return this.json('GET', '/api/v1/operator/audit'); }
}
