// What the UI sends the daemon: bodies labelled as JSON (the daemon answers 415 otherwise),
// nothing kept in the browser's HTTP cache, the consent with its version, the operator's
// requests; and errors as the daemon words them.
import {test, beforeEach, afterEach} from 'node:test';
import assert from 'node:assert/strict';
import {StationApi, ApiError} from '../../app/api.js';

let sent;
let answer;
const realFetch = globalThis.fetch;
beforeEach(() => {
  sent = [];
  answer = () => new Response('{}', {status: 200, headers: {'Content-Type': 'application/json'}});
  globalThis.fetch = async (url, options) => {
    sent.push({url, ...options, body: options.body === undefined ? undefined : JSON.parse(options.body)});
    return answer();
  };
});
afterEach(() => { globalThis.fetch = realFetch; });

test('every request with a body says it is JSON; every request bypasses the HTTP cache; the token goes along', async () => {
  const api = new StationApi();
  api.token = 'customer-token';
  await api.startScan('2026-12');
  await api.addGarment('s1', {pattern: 't_shirt'});
  await api.changeGarment('s1', 'g1', {colour: '#ffffff'});
  await api.shareLink('s1');
  await api.revokeShareLinks('s1');
  await api.measurements('s1');
  for (const request of sent) {
    assert.equal(request.cache, 'no-store', `${request.method} ${request.url}`);
    assert.equal(request.headers.Authorization, 'Bearer customer-token');
    if (request.body !== undefined) assert.equal(request.headers['Content-Type'], 'application/json', `${request.method} ${request.url}`);
    else assert.equal(request.headers['Content-Type'], undefined);
  }
  assert.ok(sent.filter((r) => r.body !== undefined).length >= 4);
});

test('a scan starts with the consent and the version of the text agreed to', async () => {
  await new StationApi().startScan('2026-12');
  assert.deepEqual(sent[0], {...sent[0], method: 'POST', url: '/api/v1/scans', body: {consent: true, consent_version: '2026-12'}});
});

test('download links are made and revoked on the scan\'s share path', async () => {
  const api = new StationApi();
  await api.shareLink('s1');
  await api.revokeShareLinks('s1');
  assert.deepEqual(sent.map((r) => `${r.method} ${r.url}`), ['POST /api/v1/scans/s1/share', 'DELETE /api/v1/scans/s1/share']);
});

test('the operator\'s test scan says whether its frames are kept; all scans are deleted at once', async () => {
  const api = new StationApi();
  await api.operatorTestScan(true);
  await api.operatorTestScan(false);
  await api.operatorDeleteAllScans();
  assert.deepEqual(sent.map((r) => [r.method, r.url, r.body]), [
    ['POST', '/api/v1/operator/test-scan', {keep_frames: true}],
    ['POST', '/api/v1/operator/test-scan', {keep_frames: false}],
    ['DELETE', '/api/v1/operator/scans', undefined],
  ]);
});

test('a refusal carries the daemon\'s code and message; no answer at all says the station is not answering', async () => {
  answer = () => new Response('{"error":{"code":"sharing_off","message":"this station has no download links"}}',
                              {status: 409, headers: {'Content-Type': 'application/json'}});
  await assert.rejects(new StationApi().shareLink('s1'), (e) => e instanceof ApiError && e.status === 409 && e.code === 'sharing_off' &&
    e.message === 'this station has no download links');
  globalThis.fetch = async () => { throw new TypeError('fetch failed'); };
  await assert.rejects(new StationApi().status(), (e) => e.status === 0 && /not answering/.test(e.message));
});
