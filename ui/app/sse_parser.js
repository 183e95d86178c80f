// The Server-Sent Events format, as the HTML standard's event-stream parsing defines it, on text
// that arrives in pieces of any size: lines end with CRLF, LF or CR (a CR at the end of a piece
// may be the first half of a CRLF); "field: value" lines, one space after the colon dropped;
// "data" lines joined with newlines; "id" kept as the last event id (one holding NUL is
// ignored); "retry" (digits only) the reconnection delay; a line starting with ":" a comment; a
// blank line ends the event, which is dispatched only if it had data. What a stream ends with
// before its blank line is dropped (resetEvent() when a connection ends).

export class SseParser {
  constructor({retryMs = 2000} = {}) {
    this.lastEventId = '';
    this.retryMs = retryMs;
    this.resetEvent();
  }

  // Forgets the event being read, and the half line: a new connection starts afresh (the last
  // event id and the retry delay are kept).
  resetEvent() {
    this.type = '';
    this.data = [];
    this.idBuffer = this.lastEventId;
    this.pending = '';  // the start of a line whose end has not come yet
    this.afterCr = false;  // the last piece ended with CR: a LF first in the next ends that line
    this.started = false;  // a byte order mark is dropped at the stream's very start only
  }

  // The events that `text` completes: [{type, data, id}].
  feed(text) {
    if (!this.started && text.length) {
      this.started = true;
      if (text.startsWith('\uFEFF')) text = text.slice(1);
    }
    if (this.afterCr && text.startsWith('\n')) text = text.slice(1);
    this.afterCr = false;
    const events = [];
    let start = 0;
    for (let i = 0; i < text.length; ++i) {
      const c = text[i];
      if (c !== '\n' && c !== '\r') continue;
      const event = this.line(this.pending + text.slice(start, i));
      if (event) events.push(event);
      this.pending = '';
      if (c === '\r') {
        if (i + 1 === text.length) this.afterCr = true;
        else if (text[i + 1] === '\n') ++i;
      }
      start = i + 1;
    }
    this.pending += text.slice(start);
    return events;
  }

  line(line) {
    if (line === '') return this.dispatch();
    if (line.startsWith(':')) return null;
    const colon = line.indexOf(':');
    const field = colon < 0 ? line : line.slice(0, colon);
    let value = colon < 0 ? '' : line.slice(colon + 1);
    if (value.startsWith(' ')) value = value.slice(1);
    if (field === 'event') this.type = value;
    else if (field === 'data') this.data.push(value);
    else if (field === 'id' && !value.includes('\0')) this.idBuffer = value;
    else if (field === 'retry' && /^\d+$/.test(value)) this.retryMs = Number(value);
    return null;
  }

  dispatch() {
    this.lastEventId = this.idBuffer;
    const event = this.data.length ? {type: this.type || 'message', data: this.data.join('\n'), id: this.lastEventId} : null;
    this.type = '';
    this.data = [];
    return event;
  }
}
