// The real scanstationd for a browser test: its own config and data folder, a free loopback
// port (readiness from the "listening on" line it prints, never a sleep), the UI from this
// repository's ui/. CTest passes the binary and the recording of the test rig in the environment.
import {spawn, execFileSync} from 'node:child_process';
import {mkdtempSync, writeFileSync, rmSync, existsSync, chmodSync} from 'node:fs';
import {createServer} from 'node:net';
import {tmpdir} from 'node:os';
import {join, resolve} from 'node:path';
import {once} from 'node:events';
import {randomBytes} from 'node:crypto';

// As a station's would be: 40 random characters (the daemon refuses short or shipped tokens).
export const kOperatorToken = 'Ub7Kq2XvLm9ZrT4NcW8sJd5HfA3gPe6yVt1oQi0B';
const kUi = resolve(import.meta.dirname, '../../..');

export function requiredEnvironment(name) {
  const value = process.env[name];
  if (!value || !existsSync(value)) throw new Error(`${name} must name an existing path (CTest sets it), got '${value ?? ''}'`);
  return value;
}

// A port nothing listens on now, from the kernel.
async function freePort() {
  const server = createServer();
  await new Promise((resolveListen) => server.listen(0, '127.0.0.1', resolveListen));
  const {port} = server.address();
  await new Promise((resolveClose) => server.close(resolveClose));
  return port;
}

export class Daemon {
  // faults: the simulated rig's query string (README), e.g. 'interlock_ms=300'.
  // shareLinks: download links (QR codes) on a listener of their own, over TLS with a certificate
  // made for the test (a browser opens them with ignoreHTTPSErrors); none by default.
  constructor({faults = '', retentionSeconds = 86400, shareLinks = false} = {}) {
    this.binary = requiredEnvironment('SCANSTATION_DAEMON');
    this.recording = requiredEnvironment('SCANSTATION_RECORDING');
    this.folder = mkdtempSync(join(tmpdir(), 'scanstation-ui-'));
    this.faults = faults;
    this.retentionSeconds = retentionSeconds;
    this.shareLinks = shareLinks;
    this.port = 0;  // 0 until started; a restart keeps the port, as a station's would
    this.linksPort = 0;
    this.log = '';
  }

  config() {
    const rig = `sim:${this.recording}${this.faults ? `?${this.faults}` : ''}`;
    const links = `[downloads]\nlisten = "127.0.0.1:${this.linksPort}"\npublic_url = "https://127.0.0.1:${this.linksPort}"\n` +
                  `tls_certificate = "${join(this.folder, 'links.crt')}"\ntls_key = "${join(this.folder, 'links.key')}"\n`;
    return `[server]\nlisten = "127.0.0.1:${this.port}"\nui = "${kUi}"\n` +
           `[store]\ndata = "${join(this.folder, 'data')}"\nretention_seconds = ${this.retentionSeconds}\n` +
           `station_key_file = "${join(this.folder, 'station-key')}"\n` +
           `[rig]\nbackend = "${rig}"\n[access]\noperator_token_file = "${join(this.folder, 'operator-token')}"\n` +
           (this.shareLinks ? links : '') + '[log]\nlevel = "warn"\n';
  }

  // The links' certificate and port, once: the links' address is in the config, so its port is
  // chosen before the daemon starts (and kept across restarts, as a station's would be).
  async prepareLinks() {
    if (!this.shareLinks || this.linksPort) return;
    this.linksPort = await freePort();
    execFileSync('openssl', ['req', '-x509', '-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:prime256v1', '-nodes', '-days', '2',
                             '-subj', '/CN=127.0.0.1', '-addext', 'subjectAltName=IP:127.0.0.1',
                             '-keyout', join(this.folder, 'links.key'), '-out', join(this.folder, 'links.crt')], {stdio: 'ignore'});
    chmodSync(join(this.folder, 'links.key'), 0o600);  // the daemon takes a key no one else may read
  }

  async start() {
    const config = join(this.folder, 'scanstation.toml');
    await this.prepareLinks();
    writeFileSync(config, this.config());
    writeFileSync(join(this.folder, 'operator-token'), `${kOperatorToken}\n`, {mode: 0o600});
    // The station key, once: a restart must open the scans sealed before it.
    if (!existsSync(join(this.folder, 'station-key')))
      writeFileSync(join(this.folder, 'station-key'), `${randomBytes(32).toString('base64')}\n`, {mode: 0o600});
    this.process = spawn(this.binary, ['--config', config], {stdio: ['ignore', 'pipe', 'pipe']});
    this.process.stderr.on('data', (chunk) => { this.log += chunk; });
    const exited = once(this.process, 'exit').then(([code]) => { throw new Error(`scanstationd exited (${code}) before it listened:\n${this.log}`); });
    const listening = new Promise((resolveListening) => {
      let out = '';
      this.process.stdout.on('data', (chunk) => {
        out += chunk;
        const match = /listening on http:\/\/127\.0\.0\.1:(\d+)/.exec(out);
        if (match) resolveListening(Number(match[1]));
      });
    });
    this.port = await Promise.race([listening, exited]);
    exited.catch(() => {});
    return this.url;
  }

  get url() { return `http://127.0.0.1:${this.port}`; }

  async stop(signal = 'SIGTERM') {
    if (!this.process || this.process.exitCode !== null) return;
    const exited = once(this.process, 'exit');
    this.process.kill(signal);
    await exited;
  }

  async restart(signal = 'SIGKILL') {
    await this.stop(signal);
    return this.start();
  }

  async dispose() {
    await this.stop('SIGKILL');
    rmSync(this.folder, {recursive: true, force: true});
  }
}
