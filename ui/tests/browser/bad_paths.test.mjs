// What a customer sees when things go wrong: the booth's door opening during the capture, a
// camera head failing, the daemon restarting in the middle of a session, a station without
// download links. Each ends with a clear message and a way on, never a stuck or blank screen.
import {test, after} from 'node:test';
import assert from 'node:assert/strict';
import {Daemon} from './support/daemon.mjs';
import {launch, openStation, tap} from './support/browser.mjs';
import {inspectScreenshot} from './support/pixels.mjs';
import {onScreen, consentAndScan, scanToBody, screenshot, assertStageNotBlank, customer, browserStorage, kNothingStored} from './support/flow.mjs';

const daemons = [];
let browser;
after(async () => {
  await browser?.close();
  for (const d of daemons) await d.dispose();
});

async function stationWith(faults) {
  const daemon = new Daemon({faults});
  daemons.push(daemon);
  await daemon.start();
  browser ??= await launch();
  return {daemon, ...(await openStation(browser, daemon.url))};
}

test('the door opening during the capture stops it and says what to do', async () => {
  const {page, errors} = await stationWith('pace=real&interlock_ms=400');
  await consentAndScan(page);
  const problem = page.getByRole('alert');
  await problem.waitFor({state: 'visible', timeout: 30000});
  assert.match(await problem.innerText(), /door opened/i);
  assert.ok(await page.getByRole('button', {name: 'Try again'}).isVisible());
  assert.ok(!(await page.getByRole('button', {name: 'I\'m ready'}).isVisible()));
  await screenshot(page, 'portrait-scan-interlock');
  assert.deepEqual(errors, []);
});

test('a head failing ends in a failed scan, that head marked, and a way to try again', async () => {
  const {page, errors} = await stationWith('disconnect=front-low:5');
  await consentAndScan(page);
  const problem = page.getByRole('alert');
  await problem.waitFor({state: 'visible', timeout: 30000});
  assert.match(await problem.innerText(), /camera stopped working/i);
  await page.waitForSelector('#heads li.fault[data-head="front-low"]');
  await screenshot(page, 'portrait-scan-head-failed');
  // "Try again" starts a new scan; this rig fails again the same way, and says so again.
  await tap(page, page.getByRole('button', {name: 'Try again'}));
  await page.waitForFunction(() => document.querySelector('#scan-problem').hidden === false &&
    window.scanstation.session.scanId !== null);
  assert.deepEqual(errors, []);
});

test('the daemon restarting mid-session: the page says so, reconnects (both streams), and the session goes on', async () => {
  const {page, daemon, errors} = await stationWith('');
  await scanToBody(page);
  await daemon.stop('SIGKILL');
  await page.waitForFunction(() => document.querySelector('#connection').textContent.includes('Reconnecting'));
  await screenshot(page, 'portrait-body-reconnecting');
  await daemon.start();
  await page.waitForFunction(() => document.querySelector('#connection').textContent === '', null, {timeout: 20000});
  // The customer's token and scan survived the restart: dressing works.
  await tap(page, page.getByRole('button', {name: 'Try on garments'}));
  await onScreen(page, 'dress');
  await tap(page, page.getByRole('button', {name: 'Put on tight trousers'}));
  await page.waitForFunction(() => window.scanstation.wardrobe.worn.length === 1, null, {timeout: 30000});
  await assertStageNotBlank(page, inspectScreenshot, 'portrait-dress-after-restart');
  // This station has no download links: the customer is told so, with the ways on.
  await tap(page, page.getByRole('button', {name: 'Done'}));
  await tap(page, page.getByRole('button', {name: 'Save or delete'}));
  await onScreen(page, 'export');
  assert.match(await page.locator('#no-share').innerText(), /taken home only by a link on your phone, and this station does not offer one/);
  assert.equal(await page.getByRole('button', {name: /phone|download/i}).count(), 0);
  for (const name of ['Delete my data', 'Finish']) assert.ok(await page.getByRole('button', {name}).isVisible(), name);
  await screenshot(page, 'portrait-export-no-links');
  // A reload (a kiosk's browser restarting) starts afresh: the browser kept nothing of the customer.
  const {id} = await customer(page);
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]');
  await onScreen(page, 'welcome');
  assert.deepEqual(await customer(page), {id: null, token: null});
  assert.deepEqual(await browserStorage(page), kNothingStored);
  assert.ok(id, 'there was no scan');
  assert.deepEqual(errors, []);
});
