// What one customer's screen may learn of another's: nothing. The station's stream carries only
// station events (hello, rig, busy or idle), with no scan's id; a scan's events come only on its
// own stream, with its own token, and replay only its own. And the customer's page has no way to
// the staff's screen, which is a page of its own at /staff.
import {test, before, after} from 'node:test';
import assert from 'node:assert/strict';
import {Daemon} from './support/daemon.mjs';
import {launch, openStation, tap} from './support/browser.mjs';
import {onScreen, scanToBody, customer, readStream, screenshot} from './support/flow.mjs';

let daemon, browser;
before(async () => {
  daemon = new Daemon({shareLinks: true});
  await daemon.start();
  browser = await launch();
});
after(async () => {
  await browser?.close();
  await daemon?.dispose();
});

// Everything the page's two streams emit, from now: [stream, type, data].
async function recordEvents(page) {
  await page.evaluate(() => {
    window.heard = [];
    for (const [name, bus] of [['station', window.scanstation.events.events], ['scan', window.scanstation.scanEvents]]) {
      const emit = bus.emit.bind(bus);
      bus.emit = (type, data) => {
        window.heard.push([name, type, data]);
        emit(type, data);
      };
    }
  });
}
const heard = (page) => page.evaluate(() => window.heard);

// The raw stream's events: [{id, type, data}].
const events = (text) => [...text.matchAll(/(?:^|\n)(?:id: (\d+)\n)?event: (\w+)\ndata: (.*)\n/g)]
  .map(([, id, type, data]) => ({id: id === undefined ? null : Number(id), type, data: JSON.parse(data)}));

// The scan an event of a scan's stream is of (a garment's event names its garment's scan).
const scanOf = (type, data) => (type === 'garment' ? data.scan : data.id);

let first = null, second = null;  // the two customers' {id, token}

test('a customer\'s scan goes on its own stream: the station\'s stream and a second screen learn only busy and idle', async () => {
  const publicStream = readStream(daemon.url, '/api/v1/events', {until: (text) => /"state":"idle"/.test(text)});
  const kiosk = await openStation(browser, daemon.url);
  const other = await openStation(browser, daemon.url);
  await recordEvents(other.page);
  await scanToBody(kiosk.page);
  first = await customer(kiosk.page);
  const raw = await publicStream;
  const types = new Set(events(raw).map((e) => e.type));
  assert.ok(types.has('station'), `the station's stream said nothing of the scan starting and ending: ${[...types]}`);
  assert.deepEqual([...types].filter((t) => !['hello', 'rig', 'station'].includes(t)), []);
  assert.ok(!raw.includes(first.id), 'the station\'s stream names the customer\'s scan');
  const seen = await heard(other.page);
  assert.ok(seen.some(([, type, data]) => type === 'station' && data.state === 'busy'), 'the second screen did not hear the station busy');
  assert.deepEqual(seen.filter(([stream, type]) => stream === 'scan' || !['hello', 'rig', 'station', 'connection'].includes(type)), []);
  assert.ok(!JSON.stringify(seen).includes(first.id), 'the second screen learnt the first customer\'s scan id');
  assert.deepEqual([...kiosk.errors, ...other.errors], []);
  // The first customer leaves; the second screen's customer scans next.
  await tap(kiosk.page, kiosk.page.getByRole('button', {name: 'Save or delete'}));
  await tap(kiosk.page, kiosk.page.getByRole('button', {name: 'Finish'}));
  await onScreen(kiosk.page, 'welcome');
  await kiosk.context.close();

  await scanToBody(other.page);
  second = await customer(other.page);
  const own = (await heard(other.page)).filter(([stream, type]) => stream === 'scan' && ['scan', 'progress', 'garment'].includes(type));
  assert.ok(own.length >= 2, `the second customer's screen followed its scan on ${own.length} events`);
  assert.deepEqual(own.filter(([, type, data]) => scanOf(type, data) !== second.id), [], 'the scan\'s stream sent another scan\'s events');
  assert.deepEqual(other.errors, []);
  await other.context.close();
});

test('a scan\'s stream needs its own token, and replays only its own events', async () => {
  assert.ok(first && second, 'the first test made no scans');
  for (const headers of [{}, {Authorization: 'Bearer not-a-token'}, {Authorization: `Bearer ${second.token}`}]) {
    const response = await fetch(`${daemon.url}/api/v1/scans/${first.id}/events`, {headers});
    assert.ok([401, 403].includes(response.status), `the first scan's stream answers ${response.status} to ${JSON.stringify(headers)}`);
    await response.body?.cancel();
  }
  // From the start of what the station retains (the first scan's events came before the
  // second's) up to the second scan becoming ready: the second scan's events only.
  const replay = await readStream(daemon.url, `/api/v1/scans/${second.id}/events`,
    {token: second.token, lastEventId: 0, until: (text) => /"state":"ready"/.test(text)});
  const replayed = events(replay).filter((e) => e.type !== 'hello');
  assert.ok(replayed.length >= 2, `only ${replayed.length} events replayed`);
  assert.deepEqual(replayed.filter((e) => !['scan', 'progress', 'garment'].includes(e.type) || scanOf(e.type, e.data) !== second.id), []);
  assert.ok(!replay.includes(first.id), 'the second scan\'s stream names the first scan');
});

test('the customer\'s page has no way to the staff\'s screen; the staff\'s page is at /staff', async () => {
  const {page, context, errors} = await openStation(browser, daemon.url, {orientation: 'landscape'});
  assert.equal(await page.getByRole('button', {name: /staff|operator/i}).count(), 0);
  assert.equal(await page.locator('#operator-login, #operator-panel, [data-screen="operator"]').count(), 0);
  assert.equal(await page.evaluate(() => window.scanstation.screens.has('operator')), false);
  const staff = await page.goto(`${daemon.url}/staff`);
  assert.equal(staff.status(), 200);
  await page.waitForSelector('body[data-ready="true"]');
  assert.ok(await page.getByLabel('Operator token').isVisible());
  await screenshot(page, 'landscape-staff-page');
  assert.deepEqual(errors, []);
  await context.close();
});
