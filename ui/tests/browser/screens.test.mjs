// Every screen in the operator desk's landscape (the portrait ones come from the other tests),
// the staff's page at /staff among them, with the touch rules checked on each: targets of at
// least 48 px, no text under 16 px, an accessible name on every control. Finish ends the
// customer's download links at once.
import {test, before, after} from 'node:test';
import assert from 'node:assert/strict';
import {Daemon, kOperatorToken} from './support/daemon.mjs';
import {launch, openStation, tap} from './support/browser.mjs';
import {onScreen, openStaffPanel, scanToBody, screenshot, customer, browserStorage, kNothingStored} from './support/flow.mjs';

let daemon, browser, station;
before(async () => {
  daemon = new Daemon({shareLinks: true});
  await daemon.start();
  browser = await launch();
  station = await openStation(browser, daemon.url, {orientation: 'landscape'});
});
after(async () => {
  await browser?.close();
  await daemon?.dispose();
});

// What breaks the touch rules among the visible controls and text of the page.
async function touchProblems(page) {
  return page.evaluate(() => {
    const problems = [];
    const visible = (e) => e.getClientRects().length > 0 && getComputedStyle(e).visibility !== 'hidden';
    for (const e of document.querySelectorAll('button, input, select, [role=radio]')) {
      if (!visible(e)) continue;
      const box = e.getBoundingClientRect();
      const name = e.getAttribute('aria-label') || e.textContent.trim() || e.labels?.[0]?.textContent.trim();
      if (!name) problems.push(`a ${e.tagName.toLowerCase()} without a name`);
      if (e.type !== 'range' && (box.width < 48 || box.height < 48)) problems.push(`'${name}' is ${Math.round(box.width)}x${Math.round(box.height)} px`);
    }
    for (const e of document.querySelectorAll('body *')) {
      if (!visible(e) || ![...e.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim())) continue;
      const size = parseFloat(getComputedStyle(e).fontSize);
      if (size < 16) problems.push(`text '${e.textContent.trim().slice(0, 30)}' at ${size} px`);
    }
    return problems;
  });
}

async function check(page, name) {
  await screenshot(page, `landscape-${name}`);
  assert.deepEqual(await touchProblems(page), [], name);
}

test('welcome, consent and scan', async () => {
  const {page} = station;
  await onScreen(page, 'welcome');
  await check(page, 'welcome');
  await tap(page, page.getByRole('button', {name: 'Start'}));
  await check(page, 'consent');
  assert.match(await page.locator('#retention').innerText(), /24 hours/);
  await tap(page, page.getByRole('button', {name: 'Yes, scan me'}));
  await check(page, 'scan');
  await tap(page, page.getByRole('button', {name: 'Cancel'}));
  await onScreen(page, 'welcome');
});

test('body, dress, sketch and export', async () => {
  const {page} = station;
  await scanToBody(page);
  await check(page, 'body');
  await tap(page, page.getByRole('button', {name: 'Try on garments'}));
  await tap(page, page.getByRole('button', {name: 'Put on tight trousers'}));
  await page.waitForFunction(() => window.scanstation.wardrobe.worn.length === 1, null, {timeout: 30000});
  await tap(page, page.getByRole('button', {name: 'Show mesh'}));
  await check(page, 'dress-mesh');
  await tap(page, page.getByRole('button', {name: 'Show points'}));
  await tap(page, page.getByRole('button', {name: 'Side view'}));
  await check(page, 'dress-points-side');
  await tap(page, page.getByRole('button', {name: 'Show surface'}));
  await tap(page, page.getByRole('button', {name: 'Sketch a garment'}));
  await check(page, 'sketch');
  await tap(page, page.getByRole('button', {name: 'Done'}));
  await tap(page, page.getByRole('button', {name: 'Done'}));
  await tap(page, page.getByRole('button', {name: 'Save or delete'}));
  await check(page, 'export');
  await tap(page, page.getByRole('button', {name: 'Get them on my phone (QR code)'}));
  await page.getByRole('img', {name: 'QR code of the download link for your phone'}).waitFor();
  await check(page, 'export-qr');
  const link = await page.locator('.share-url').innerText();
  await tap(page, page.getByRole('button', {name: 'Close'}));
  // Finish: the link ends now, not at the end of its lifetime with the next customer in the
  // booth; the page forgets the scan, which the station keeps for its retention period.
  const {id} = await customer(page);
  const request = await browser.newContext({ignoreHTTPSErrors: true});
  assert.equal((await request.request.get(link)).status(), 200);
  await tap(page, page.getByRole('button', {name: 'Finish'}));
  await onScreen(page, 'welcome');
  assert.ok([404, 410].includes((await request.request.get(link)).status()), 'the download link outlived Finish');
  await request.close();
  assert.deepEqual(await customer(page), {id: null, token: null});
  assert.deepEqual(await browserStorage(page), kNothingStored);
  const kept = await fetch(`${daemon.url}/api/v1/operator/scans`, {headers: {Authorization: `Bearer ${kOperatorToken}`}});
  assert.ok((await kept.json()).scans.some((s) => s.id === id && s.state === 'ready'), 'the scan went with the link');
  assert.deepEqual(station.errors, []);
});

test('the staff\'s page at /staff: the token, the rig, a test scan keeping its frames, the audit, deleting every scan, Lock', async () => {
  const {page, errors} = await openStation(browser, daemon.url, {orientation: 'landscape', path: '/staff'});
  await check(page, 'staff-login');
  await openStaffPanel(page, 'not-the-token-at-all');
  await page.waitForFunction(() => document.querySelector('#operator-error').textContent.includes('not the operator'));
  assert.equal(await page.getByLabel('Operator token').inputValue(), '', 'the token typed stays in the field');
  await openStaffPanel(page, kOperatorToken);
  await page.waitForSelector('#operator-panel:not([hidden])');
  await page.waitForFunction(() => document.querySelectorAll('#op-heads tr').length === 12);
  assert.match(await page.locator('#op-interlock').innerText(), /closed/);
  assert.match(await page.locator('#op-station').innerText(), /idle/);
  assert.ok((await page.locator('#op-scans tr').count()) >= 1, 'the customer scan of the other test is not listed');
  assert.ok((await page.locator('#op-audit tr').count()) >= 1, 'the audit log shows nothing');
  await check(page, 'staff');
  // A customer at the scan screen meanwhile: "I'm ready" waits while the test scan runs.
  const kiosk = station.page;
  await tap(kiosk, kiosk.getByRole('button', {name: 'Start'}));
  await tap(kiosk, kiosk.getByRole('button', {name: 'Yes, scan me'}));
  await onScreen(kiosk, 'scan');
  await page.getByLabel('Keep the frames of this test scan').check();
  await tap(page, page.getByRole('button', {name: 'Test scan'}));
  await page.waitForFunction(() => /started; its frames are kept/.test(document.querySelector('#op-message').textContent));
  assert.equal(await page.getByLabel('Keep the frames of this test scan').isChecked(), false, 'keeping frames carried over to the next test scan');
  await kiosk.waitForSelector('#scan-busy:not([hidden])');
  assert.ok(await kiosk.getByRole('button', {name: 'I\'m ready'}).isDisabled());
  await check(kiosk, 'scan-busy');
  // The station's busy and idle events bring the list up to date, and free the customer's scan.
  await page.waitForFunction(() => /test/.test(document.querySelector('#op-scans tr')?.textContent ?? ''));
  await page.waitForFunction(() => document.querySelector('#op-station').textContent === 'idle', null, {timeout: 120000});
  await kiosk.waitForSelector('#scan-busy[hidden]', {state: 'attached'});
  assert.ok(await kiosk.getByRole('button', {name: 'I\'m ready'}).isEnabled());
  await tap(kiosk, kiosk.getByRole('button', {name: 'Cancel'}));
  await onScreen(kiosk, 'welcome');
  await tap(page, page.getByRole('button', {name: 'Delete all scans'}));
  await check(page, 'staff-delete-all');
  await tap(page, page.getByRole('button', {name: 'Delete them all'}));
  await page.waitForFunction(() => /^Deleted \d+ scans?\.$/.test(document.querySelector('#op-message').textContent));
  await page.waitForFunction(() => document.querySelectorAll('#op-scans tr').length === 0);
  // Lock: the token is forgotten and what it showed is gone; nothing was ever stored.
  await tap(page, page.getByRole('button', {name: 'Lock'}));
  await page.waitForSelector('#operator-panel[hidden]', {state: 'attached'});
  assert.equal(await page.locator('#op-scans tr, #op-audit tr, #op-heads tr').count(), 0);
  assert.deepEqual(await browserStorage(page), kNothingStored);
  assert.deepEqual(errors, []);
  await page.context().close();
});

test('a screen left alone warns, then goes back to the welcome screen', async () => {
  // 9 s: the warning shows for the last 3, time enough to look at it and tap on a busy machine.
  const {page} = await openStation(browser, daemon.url, {orientation: 'landscape', query: '?idle=9'});
  await tap(page, page.getByRole('button', {name: 'Start'}));
  await onScreen(page, 'consent');
  await page.waitForSelector('#idle-warning[open]', {timeout: 12000});
  await check(page, 'idle-warning');
  await tap(page, page.getByRole('button', {name: 'I\'m still here'}));
  assert.ok(!(await page.locator('#idle-warning').evaluate((d) => d.open)));
  await onScreen(page, 'welcome', 15000);
  await page.context().close();
});
