// A screen left alone goes back to the start: after `timeoutMs` without a touch, a warning with
// `warningMs` left; a touch anywhere (or "I'm still here") starts the wait again. What the
// customer left follows the station's retention rule; nothing is deleted here.

export class IdleTimer {
  constructor({timeoutMs, warningMs, onWarn, onTick, onTimeout, now = () => performance.now()}) {
    Object.assign(this, {timeoutMs, warningMs, onWarn, onTick, onTimeout, now});
    this.armed = false;
    this.warned = false;
    this.last = now();
    this.interval = null;
  }

  arm() {
    this.armed = true;
    this.touch();
    this.interval ??= setInterval(() => this.check(), 250);
  }

  disarm() {
    this.armed = false;
    clearInterval(this.interval);
    this.interval = null;
  }

  touch() {
    this.last = this.now();
    if (this.warned) {
      this.warned = false;
      this.onWarn(false);
    }
  }

  // Exposed for the tests: what happens when `elapsed` has passed.
  check() {
    if (!this.armed) return;
    const left = this.timeoutMs - (this.now() - this.last);
    if (left <= 0) {
      this.disarm();
      this.warned = false;
      this.onWarn(false);
      this.onTimeout();
    } else if (left <= this.warningMs) {
      if (!this.warned) {
        this.warned = true;
        this.onWarn(true);
      }
      this.onTick(Math.ceil(left / 1000));
    }
  }
}
