// Callbacks by event type: on(type, handler) returns what removes it; emit(type, data) calls
// each handler of that type.

export class Emitter {
  constructor() { this.handlers = new Map(); }

  on(type, handler) {
    if (!this.handlers.has(type)) this.handlers.set(type, new Set());
    this.handlers.get(type).add(handler);
    return () => this.handlers.get(type).delete(handler);
  }

  emit(type, data) {
    for (const handler of this.handlers.get(type) ?? []) handler(data);
  }
}
