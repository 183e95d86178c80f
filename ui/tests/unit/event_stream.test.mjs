// The event stream against a real HTTP server on loopback: what it sends, how it reconnects.
import {test, after} from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import {once} from 'node:events';
import {EventStream} from '../../app/event_stream.js';

// A server that answers the n-th request (from 0) with answers[n](request, response); it keeps
// every request.
async function server(answers) {
  const requests = [];
  const s = http.createServer((request, response) => {
    requests.push(request);
    answers[Math.min(requests.length, answers.length) - 1](request, response);
  });
  s.listen(0, '127.0.0.1');
  await once(s, 'listening');
  after(() => s.close());
  return {url: `http://127.0.0.1:${s.address().port}/events`, requests};
}

const sse = (response, text, {end = false} = {}) => {
  if (!response.headersSent) response.writeHead(200, {'Content-Type': 'text/event-stream'});
  if (end) response.end(text);
  else response.write(text);
};

// The next `type` event the stream emits.
const next = (stream, type) => new Promise((resolve) => { const off = stream.on(type, (data) => { off(); resolve(data); }); });

test('events arrive parsed, with the headers given; after a drop it reconnects with Last-Event-ID', async () => {
  const {url, requests} = await server([
    (request, response) => {
      sse(response, 'retry: 1\nevent: hello\ndata: {"last_id":0}\n\nid: 1\nevent: scan\ndata: {"id":"s1","state":"capturing"}\n\n');
      sse(response, 'id: 2\nevent: progress\ndata: not json\n\nid: 3\nevent: progress\ndata: {"id":"s1","progress":0.5}\n\n');
      sse(response, 'id: 4\nevent: progress\ndata: {"half":', {end: true});  // dropped mid-event
    },
    (request, response) => sse(response, 'event: hello\ndata: {"last_id":3}\n\nid: 5\nevent: scan\ndata: {"id":"s1","state":"ready"}\n\n'),
  ]);
  const stream = new EventStream(url, {headers: {Authorization: 'Bearer t0ken'}});
  const seen = [];
  for (const type of ['hello', 'scan', 'progress', 'connection']) stream.on(type, (data) => seen.push([type, data]));
  const ready = new Promise((resolve) => stream.on('scan', (scan) => { if (scan.state === 'ready') resolve(); }));
  stream.open();
  await ready;
  stream.close();
  assert.deepEqual(seen, [
    ['connection', {connected: true}], ['hello', {last_id: 0}],
    ['scan', {id: 's1', state: 'capturing'}], ['progress', {id: 's1', progress: 0.5}],
    ['connection', {connected: false}],
    ['connection', {connected: true}], ['hello', {last_id: 3}], ['scan', {id: 's1', state: 'ready'}],
  ]);
  assert.equal(requests[0].headers.authorization, 'Bearer t0ken');
  assert.equal(requests[0].headers.accept, 'text/event-stream');
  assert.equal(requests[0].headers['last-event-id'], undefined);
  assert.equal(requests[1].headers.authorization, 'Bearer t0ken');
  assert.equal(requests[1].headers['last-event-id'], '3', 'the event cut off in the middle counted as seen');
});

test('an answer that is not a stream (a daemon half up) is tried again', async () => {
  const {url, requests} = await server([
    (request, response) => response.writeHead(503, {'Content-Type': 'application/json'}).end('{"error":{"code":"x","message":"starting"}}'),
    (request, response) => response.writeHead(200, {'Content-Type': 'text/html'}).end('<p>not events</p>'),
    (request, response) => sse(response, 'event: hello\ndata: {"last_id":0}\n\n'),
  ]);
  const stream = new EventStream(url);
  stream.parser.retryMs = 1;  // as a `retry: 1` of an earlier connection would have set it
  const hello = next(stream, 'hello');
  stream.open();
  await hello;
  stream.close();
  assert.equal(requests.length, 3);
});

test('a stream refused for good (the scan gone, the token not its) stops and says why', async () => {
  const {url, requests} = await server([
    (request, response) => response.writeHead(404, {'Content-Type': 'application/json'}).end('{"error":{"code":"not_found","message":"no scan s9"}}'),
  ]);
  const stream = new EventStream(url);
  const refused = next(stream, 'refused');
  stream.open();
  assert.deepEqual(await refused, {status: 404, message: 'no scan s9'});
  assert.equal(stream.connection, null, 'it still means to reconnect');
  assert.equal(requests.length, 1);
});

test('close() ends the request, and reports no lost connection', async () => {
  let closed = null;
  const {url} = await server([(request, response) => {
    closed = once(response, 'close');
    sse(response, 'event: hello\ndata: {}\n\n');
  }]);
  const stream = new EventStream(url);
  const events = [];
  stream.on('connection', (c) => events.push(c));
  const hello = next(stream, 'hello');
  stream.open();
  await hello;
  stream.close();
  await closed;  // the server saw the request end
  assert.deepEqual(events, [{connected: true}], 'closing on purpose was reported as a lost connection');
  assert.equal(stream.connected, false);
});
