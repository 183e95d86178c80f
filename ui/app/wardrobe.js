// The garments on the customer's body, kept in step with the daemon and the 3D view: each
// garment's record (GET .../garments) and its mesh in the viewer. Garments are layered in the
// order they were put on: a new one goes over the last (trousers, then a T-shirt over them).

export class Wardrobe {
  constructor(api, viewer, onChange) {
    this.api = api;
    this.viewer = viewer;
    this.onChange = onChange;
    this.scanId = null;
    this.worn = [];  // garment records, innermost first
  }

  async load(scanId) {
    this.scanId = scanId;
    this.worn = [];
    this.viewer.clearGarments();
    for (const record of (await this.api.garments(scanId)).garments) await this.show(record);
  }

  get top() { return this.worn.at(-1) ?? null; }
  find(id) { return this.worn.find((g) => g.id === id) ?? null; }

  // The record's mesh into the view, the record into the list (replacing one of the same id).
  async show(record) {
    const glb = await this.api.garmentGlb(this.scanId, record.id);
    await this.viewer.setGarment(record.id, glb);
    const at = this.worn.findIndex((g) => g.id === record.id);
    if (at >= 0) this.worn[at] = record;
    else this.worn.push(record);
    this.onChange();
  }

  async putOn(pattern) {
    const record = await this.api.addGarment(this.scanId, {pattern, ...(this.top ? {over: this.top.id} : {})});
    await this.show(record);
    return record;
  }

  // A change of one garment refits those worn over it too: show each again.
  async change(id, request) {
    const {garment, refitted} = await this.api.changeGarment(this.scanId, id, request);
    await this.show(garment);
    for (const other of refitted) await this.show(await this.api.garment(this.scanId, other));
    return garment;
  }

  async takeOff(id) {
    await this.api.removeGarment(this.scanId, id);
    this.forget(id);
  }

  // Gone from the view and the list (the daemon already removed it).
  forget(id) {
    this.viewer.removeGarment(id);
    this.worn = this.worn.filter((g) => g.id !== id);
    this.onChange();
  }

  // At once on screen; then kept by the daemon, so that the exported scene has it too.
  async setColour(id, colour) {
    this.viewer.setGarmentColour(id, colour);
    return this.change(id, {colour});
  }

  clear() {
    this.scanId = null;
    this.worn = [];
    this.viewer.clearGarments();
  }
}
