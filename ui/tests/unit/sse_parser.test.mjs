import {test} from 'node:test';
import assert from 'node:assert/strict';
import {SseParser} from '../../app/sse_parser.js';

// Everything `pieces` completes, fed one after another to one parser.
function parse(pieces, parser = new SseParser()) {
  return pieces.flatMap((piece) => parser.feed(piece));
}

test('fields make events; a blank line ends each; the id is kept as the last one', () => {
  const parser = new SseParser();
  const events = parse(['id: 7\nevent: scan\ndata: {"id":"a"}\n\nid: 8\nevent: progress\ndata: {"p":1}\n\n'], parser);
  assert.deepEqual(events, [{type: 'scan', data: '{"id":"a"}', id: '7'}, {type: 'progress', data: '{"p":1}', id: '8'}]);
  assert.equal(parser.lastEventId, '8');
});

test('an event split anywhere, even inside a CRLF, reads as the whole', () => {
  const text = 'id: 41\r\nevent: rig\r\ndata: {"kind":"fault"}\r\n\r\n';
  for (let cut = 0; cut <= text.length; ++cut)
    assert.deepEqual(parse([text.slice(0, cut), text.slice(cut)]), [{type: 'rig', data: '{"kind":"fault"}', id: '41'}], `cut at ${cut}`);
  // One character at a time, with CR alone as the line end.
  assert.deepEqual(parse([...'event: hello\rdata: {}\r\r']), [{type: 'hello', data: '{}', id: ''}]);
});

test('comments and unknown fields are ignored; data lines join with newlines; one space after the colon is dropped', () => {
  const events = parse([': ping\n\nfoo: bar\ndata:first\ndata:  second\nevent\n\n']);
  assert.deepEqual(events, [{type: 'message', data: 'first\n second', id: ''}]);
});

test('an event without data is not dispatched, but its id is still the last one', () => {
  const parser = new SseParser();
  assert.deepEqual(parse(['id: 5\nevent: scan\n\n'], parser), []);
  assert.equal(parser.lastEventId, '5');
  // The type did not carry over to the next event.
  assert.deepEqual(parse(['data: x\n\n'], parser), [{type: 'message', data: 'x', id: '5'}]);
});

test('retry takes digits only; an id holding NUL is ignored', () => {
  const parser = new SseParser();
  parse(['retry: 1500\nretry: soon\nid: 3\n\nid: 4\0x\ndata: y\n\n'], parser);
  assert.equal(parser.retryMs, 1500);
  assert.equal(parser.lastEventId, '3');
});

test('a byte order mark opens the stream only', () => {
  assert.deepEqual(parse(['\uFEFFdata: a\n\n']), [{type: 'message', data: 'a', id: ''}]);
});

test('a connection that ends mid-event loses that event, and only it', () => {
  const parser = new SseParser();
  parse(['id: 9\ndata: seen\n\nid: 10\nevent: scan\ndata: half'], parser);
  parser.resetEvent();
  assert.equal(parser.lastEventId, '9');
  assert.deepEqual(parse(['data: next\n\n'], parser), [{type: 'message', data: 'next', id: '9'}]);
});
