// The real scanstationd for a browser test: its own config and data folder, a free loopback
// port (readiness from the "listening on" line it prints, never a sleep), the UI from this
// repository's ui/. CTest passes the binary and the recording of the test rig in the environment.
import {spawn} from 'node:child_process';
import {mkdtempSync, writeFileSync, rmSync, existsSync} from 'node:fs';
import {tmpdir} from 'node:os';
import {join, resolve} from 'node:path';
import {once} from 'node:events';

export const kOperatorToken = 'operator-token-for-the-browser-tests';
const kUi = resolve(import.meta.dirname, '../../..');

export function requiredEnvironment(name) {
  const value = process.env[name];
  if (!value || !existsSync(value)) throw new Error(`${name} must name an existing path (CTest sets it), got '${value ?? ''}'`);
  return value;
}

export class Daemon {
  // faults: the simulated rig's query string (README), e.g. 'interlock_ms=300'.
  // shareHost: [downloads] share_host, for download links (QR codes); none by default.
  constructor({faults = '', retentionSeconds = 86400, shareHost = null} = {}) {
    this.binary = requiredEnvironment('SCANSTATION_DAEMON');
    this.recording = requiredEnvironment('SCANSTATION_RECORDING');
    this.folder = mkdtempSync(join(tmpdir(), 'scanstation-ui-'));
    this.faults = faults;
    this.retentionSeconds = retentionSeconds;
    this.shareHost = shareHost;
    this.port = 0;  // 0 until started; a restart keeps the port, as a station's would
    this.log = '';
  }

  config() {
    const rig = `sim:${this.recording}${this.faults ? `?${this.faults}` : ''}`;
    return `[server]\nlisten = "127.0.0.1:${this.port}"\nui = "${kUi}"\n` +
           `[store]\ndata = "${join(this.folder, 'data')}"\nretention_seconds = ${this.retentionSeconds}\n` +
           `[rig]\nbackend = "${rig}"\n[access]\noperator_token = "${kOperatorToken}"\n` +
           (this.shareHost ? `[downloads]\nshare_host = "${this.shareHost}"\n` : '') + '[log]\nlevel = "warn"\n';
  }

  async start() {
    const config = join(this.folder, 'scanstation.toml');
    writeFileSync(config, this.config());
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
