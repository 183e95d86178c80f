import {test} from 'node:test';
import assert from 'node:assert/strict';
import {IdleTimer} from '../../app/idle_timer.js';

function timer() {
  const log = [];
  let clock = 0;
  const t = new IdleTimer({timeoutMs: 10000, warningMs: 3000, now: () => clock,
                           onWarn: (on) => log.push(on ? 'warn' : 'unwarn'), onTick: (s) => log.push(s),
                           onTimeout: () => log.push('timeout')});
  return {t, log, advance: (ms) => { clock += ms; t.check(); }};
}

test('warns before the timeout, counting down, then times out once', (t) => {
  t.mock.timers.enable({apis: ['setInterval']});
  const {t: idle, log, advance} = timer();
  idle.arm();
  advance(6000);
  assert.deepEqual(log, []);
  advance(2000);
  assert.deepEqual(log, ['warn', 2]);
  advance(2500);
  assert.deepEqual(log, ['warn', 2, 'unwarn', 'timeout']);
  advance(20000);
  assert.equal(log.filter((e) => e === 'timeout').length, 1);
  idle.disarm();
});

test('a touch during the warning starts the wait again', (t) => {
  t.mock.timers.enable({apis: ['setInterval']});
  const {t: idle, log, advance} = timer();
  idle.arm();
  advance(8000);
  idle.touch();
  advance(6000);
  assert.deepEqual(log, ['warn', 2, 'unwarn']);
  idle.disarm();
});
