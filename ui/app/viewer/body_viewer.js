// The 3D view of a scanned body and the garments on it, for the station's touch UI.
//
// One OrthographicCamera for everything: the sketch strokes are an orthographic front projection,
// so with it the locked front view maps body millimetres to pixels exactly, and orbiting keeps the
// same look (no jump between cameras). Zoom is the camera's zoom, not its distance.
//
// Frames are rendered on demand (a change schedules one requestAnimationFrame), so an idle kiosk
// draws nothing. OrbitControls runs without damping: each pointer move updates the camera at once
// and asks for one frame.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import {
  MM_PER_M, VIEW_DIRECTIONS, boxToMm, cssToNdc, extentAt, frameExtent, frontPointsMm, ndcToCss,
  usedVertices, viewExtent,
} from './front_projection.js';

const BODY_COLOUR = '#d9b59a';
const DISPLAY_MODES = ['surface', 'mesh', 'points'];
const POINT_SIZE_PX = 2.5;
const FAINT_OPACITY = 0.25;     // the surface under the wireframe in 'mesh' mode
const PART_TOLERANCE_MM = 15;   // partExtentAt's height band
const FRAME_MARGIN = 0.05;      // free space around the framed body, per side
// Framing before any body is loaded: a standing adult's box, metres.
const DEFAULT_BOX = new THREE.Box3(new THREE.Vector3(-0.3, 0, -0.15), new THREE.Vector3(0.3, 1.8, 0.15));
const FRONT_PLANE = new THREE.Plane(new THREE.Vector3(0, 0, 1), 0);  // z = 0, the front-view plane
const EDGE_ON = 1e-3;           // a line of sight this close to parallel to the plane (|cos|) misses it
const GLB_MAGIC = 0x46546c67;   // 'glTF', little-endian

// The materials one model (the body, or one garment) is drawn with, in its single colour.
class Look {
  constructor(colour, side) {
    // Pushed back a little in depth so that the wireframe drawn over it in 'mesh' mode shows.
    this.surface = new THREE.MeshStandardMaterial({
      color: colour, roughness: 0.8, metalness: 0, side,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    });
    // Transparent like the faint surface, so that both sort into the same pass, wire second.
    this.wire = new THREE.MeshBasicMaterial({ wireframe: true, transparent: true });
    this.points = new THREE.PointsMaterial({ size: POINT_SIZE_PX, sizeAttenuation: false });
    this.setColour(colour);
  }

  setColour(colour) {
    this.surface.color.set(colour);
    this.points.color.set(colour);
    this.wire.color.set(colour).multiplyScalar(0.6);  // darker, to read over its own faint surface
  }

  setMode(mode) {
    const faint = mode === 'mesh';
    this.surface.transparent = faint;
    this.surface.opacity = faint ? FAINT_OPACITY : 1;
    this.surface.needsUpdate = true;
  }

  dispose() {
    this.surface.dispose();
    this.wire.dispose();
    this.points.dispose();
  }
}

// One loaded glb as drawn: per primitive a surface, a wireframe and a point cloud over the same
// vertex arrays, of which the display mode shows some; per named material (body part), the
// front-view (x, y) mm of its vertices.
class Model {
  constructor(gltfScene, look) {
    this.look = look;
    this.group = new THREE.Group();
    this.parts = new Map();
    this.triangles = 0;
    this._geometries = [];
    gltfScene.updateMatrixWorld(true);
    gltfScene.traverse((node) => { if (node.isMesh) this._addPrimitive(node); });
    if (this._geometries.length === 0) throw new Error('no mesh in it');
    this.group.updateMatrixWorld(true);
    this.bounds = new THREE.Box3().setFromObject(this.group);
  }

  _addPrimitive(mesh) {
    const geometry = mesh.geometry;
    const position = geometry.attributes.position;
    if (!position || position.isInterleavedBufferAttribute || !(position.array instanceof Float32Array)) {
      throw new Error(`mesh '${mesh.name}': positions are not plain floats`);
    }
    if (!geometry.attributes.normal) geometry.computeVertexNormals();
    const index = geometry.index ? geometry.index.array : null;
    const vertices = usedVertices(index, position.count);
    // The point cloud draws each vertex the primitive uses once, on the shared vertex arrays.
    const cloud = new THREE.BufferGeometry();
    cloud.setAttribute('position', position);
    cloud.setIndex(new THREE.BufferAttribute(vertices, 1));
    this._geometries.push(geometry, cloud);

    const objects = {
      surface: new THREE.Mesh(geometry, this.look.surface),
      wire: new THREE.Mesh(geometry, this.look.wire),
      points: new THREE.Points(cloud, this.look.points),
    };
    objects.wire.renderOrder = 1;
    for (const [kind, object] of Object.entries(objects)) {
      object.name = `${mesh.name}:${kind}`;
      object.userData.kind = kind;
      object.matrixAutoUpdate = false;  // placed once, where the glb put it
      object.matrix.copy(mesh.matrixWorld);
      this.group.add(object);
    }

    this.triangles += (index ? index.length : position.count) / 3;
    const part = mesh.material.name;
    const points = frontPointsMm(position.array, vertices, mesh.matrixWorld.elements);
    const known = this.parts.get(part);
    this.parts.set(part, known ? concat(known, points) : points);
  }

  setMode(mode) {
    this.look.setMode(mode);
    const shown = { surface: ['surface'], mesh: ['surface', 'wire'], points: ['points'] }[mode];
    for (const object of this.group.children) object.visible = shown.includes(object.userData.kind);
  }

  dispose() {
    for (const geometry of this._geometries) geometry.dispose();
    this.look.dispose();
  }
}

function concat(a, b) {
  const out = new Float32Array(a.length + b.length);
  out.set(a);
  out.set(b, a.length);
  return out;
}

// Frees what GLTFLoader made: the geometries too when the load is abandoned, only the materials
// when the geometries live on in a Model (which draws them with its own materials).
function disposeLoaded(gltfScene, withGeometries) {
  gltfScene.traverse((node) => {
    if (!node.isMesh) return;
    if (withGeometries) node.geometry.dispose();
    for (const material of [node.material].flat()) material.dispose();
  });
}

export class BodyViewer {
  constructor(canvas) {
    this._canvas = canvas;
    canvas.style.touchAction = 'none';  // the gestures are ours, not the page's scroll or zoom
    this._renderer = new THREE.WebGLRenderer({ canvas, antialias: !softwareGl(), alpha: true });
    this._renderer.setClearColor(0x000000, 0);  // transparent: the page paints the background
    this._rendererName = rendererName(this._renderer.getContext());

    this._scene = new THREE.Scene();
    this._camera = new THREE.OrthographicCamera();
    this._scene.add(this._camera);
    this._addLights();

    this._controls = new OrbitControls(this._camera, canvas);
    this._controls.enableDamping = false;
    this._controls.zoomToCursor = true;  // pinch zooms where the fingers are, wanted for sketching
    this._controls.minZoom = 0.5;
    this._controls.maxZoom = 12;
    this._controls.touches = { ONE: THREE.TOUCH.ROTATE, TWO: THREE.TOUCH.DOLLY_PAN };
    this._controls.mouseButtons = { LEFT: THREE.MOUSE.ROTATE, MIDDLE: THREE.MOUSE.DOLLY, RIGHT: THREE.MOUSE.PAN };
    this._controls.addEventListener('change', () => this._viewChanged());

    this._loader = new GLTFLoader();
    this._body = null;
    this._garments = new Map();       // id -> Model
    this._latestLoad = new Map();     // 'body' or 'garment:id' -> the number of its newest load
    this._loads = 0;
    this._mode = 'surface';
    this._bodyColour = BODY_COLOUR;
    this._locked = false;
    this._viewSize = { width: 1, height: 1 };  // CSS pixels
    this._listeners = new Set();
    this._frames = 0;
    this._frameRequest = 0;
    this._notifyView = false;
    this._frameSize = null;           // the view's width and height to frame, metres
    this._disposed = false;

    this._onContextRestored = () => this._requestRender();
    canvas.addEventListener('webglcontextrestored', this._onContextRestored);
    this._resizeObserver = new ResizeObserver(([entry]) => this._resize(entry.contentRect));
    this._resizeObserver.observe(canvas);
    this._resize(canvas.getBoundingClientRect());
    this._frame('front');
  }

  // --- content -----------------------------------------------------------------------------

  // Both resolve true once the glb is shown, false if a later load for the same slot (or a removal,
  // or clear()) came while it was being parsed: the later call wins.
  async setBody(arrayBuffer) {
    const model = await this._load('body', 'body.glb', arrayBuffer, () => new Look(this._bodyColour, THREE.FrontSide));
    if (!model) return false;
    this._swap(this._body, model);
    this._body = model;
    this._frame('front');
    return true;
  }

  async setGarment(id, arrayBuffer) {
    id = String(id);
    const model = await this._load(`garment:${id}`, `garment ${id}.glb`, arrayBuffer,
      (gltfScene) => new Look(glbColour(gltfScene), THREE.DoubleSide));
    if (!model) return false;
    this._swap(this._garments.get(id), model);
    this._garments.set(id, model);
    return true;
  }

  removeGarment(id) {
    id = String(id);
    this._latestLoad.delete(`garment:${id}`);  // a load still under way for it is dropped
    this._swap(this._garments.get(id), null);
    this._garments.delete(id);
  }

  clearGarments() {
    for (const key of [...this._latestLoad.keys()]) if (key.startsWith('garment:')) this._latestLoad.delete(key);
    for (const garment of this._garments.values()) this._swap(garment, null);
    this._garments.clear();
  }

  clear() {
    this.clearGarments();
    this._latestLoad.delete('body');
    this._swap(this._body, null);
    this._body = null;
  }

  garmentIds() {
    return [...this._garments.keys()];
  }

  // Parses a glb into a Model, or resolves null if a newer load (or a removal) for the same slot
  // came meanwhile (and frees what it made). Rejects with `label: what was wrong`; nothing in the scene is touched here.
  async _load(slot, label, arrayBuffer, makeLook) {
    const load = ++this._loads;
    this._latestLoad.set(slot, load);
    const problem = glbProblem(arrayBuffer);
    if (problem) throw new Error(`${label}: ${problem}`);
    let gltf;
    try {
      gltf = await this._loader.parseAsync(arrayBuffer, '');
    } catch (error) {
      throw new Error(`${label}: ${error.message}`);
    }
    const look = makeLook(gltf.scene);
    let model;
    try {
      model = new Model(gltf.scene, look);
    } catch (error) {
      look.dispose();
      disposeLoaded(gltf.scene, true);
      throw new Error(`${label}: ${error.message}`);
    }
    disposeLoaded(gltf.scene, false);
    if (this._latestLoad.get(slot) !== load || this._disposed) {
      model.dispose();
      return null;
    }
    this._latestLoad.delete(slot);
    return model;
  }

  // Puts `next` (or nothing) where `previous` was, in one step, and frees `previous`.
  _swap(previous, next) {
    if (previous) {
      this._scene.remove(previous.group);
      previous.dispose();
    }
    if (next) {
      next.setMode(this._mode);
      this._scene.add(next.group);
    }
    this._requestRender();
  }

  // --- appearance --------------------------------------------------------------------------

  setDisplay(mode) {
    if (!DISPLAY_MODES.includes(mode)) throw new Error(`setDisplay: unknown mode '${mode}'`);
    this._mode = mode;
    for (const model of this._models()) model.setMode(mode);
    this._requestRender();
  }

  setBodyColour(css) {
    this._bodyColour = css;
    this._body?.look.setColour(css);
    this._requestRender();
  }

  // Ignored for an id not shown (say, one removed while it loaded).
  setGarmentColour(id, css) {
    const garment = this._garments.get(String(id));
    if (!garment) return;
    garment.look.setColour(css);
    this._requestRender();
  }

  _models() {
    return [this._body, ...this._garments.values()].filter(Boolean);
  }

  // A hemisphere light for the overall shape, and a key light that rides with the camera (up and
  // to the left of it), so that whichever side is turned to the viewer reads well.
  _addLights() {
    this._scene.add(new THREE.HemisphereLight(0xffffff, 0x5a4e46, 1.8));
    const key = new THREE.DirectionalLight(0xffffff, 1.6);
    key.position.set(-1, 1.2, 0);
    key.target.position.set(0, 0, -1);
    this._camera.add(key, key.target);
  }

  // --- view --------------------------------------------------------------------------------

  setView(name) {
    if (!(name in VIEW_DIRECTIONS)) throw new Error(`setView: unknown view '${name}'`);
    if (this._locked && name !== 'front') throw new Error(`setView: the front view is locked`);
    this._frame(name);
  }

  resetView() {
    this._frame('front');
  }

  // Locked: the front view, and one finger (or the left mouse button) no longer rotates, so the
  // sketch layer can have it; two fingers still pinch-zoom and pan, which keep the view frontal.
  // `gestureElement` is where those fingers land while locked: a sketch layer stacked exactly over
  // the canvas takes every touch, so the controls must listen there (on the same element as the
  // layer, so that the two don't take pointer capture from each other). Unlocking returns them to
  // the canvas.
  lockFrontView(locked, gestureElement = this._canvas) {
    this._locked = Boolean(locked);
    this._controls.enableRotate = !this._locked;
    this._listenOn(this._locked ? gestureElement : this._canvas);
    if (this._locked) this._frame('front');
  }

  _listenOn(element) {
    const previous = this._controls.domElement;
    if (previous === element) return;
    const touchAction = previous.style.touchAction;
    this._controls.connect(element);
    previous.style.touchAction = touchAction;  // disconnecting cleared it; its owner set it
  }

  // Jumps to `view`, framing the whole body (or a standing adult's box before there is one), with
  // the orbit target at the body's centre, its mid-height.
  _frame(view) {
    const box = this._body ? this._body.bounds : DEFAULT_BOX;
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const radius = size.length() / 2;
    const distance = 2 * radius + 1;  // the camera stays outside the body whichever way it turns
    this._frameSize = viewExtent(size.toArray(), view);
    this._camera.position.copy(centre).addScaledVector(new THREE.Vector3(...VIEW_DIRECTIONS[view]), distance);
    this._camera.up.set(0, 1, 0);
    this._camera.zoom = 1;
    this._camera.near = 0.1;
    this._camera.far = distance + radius + 1;
    this._controls.target.copy(centre);
    this._fitFrustum();
    this._controls.update();
    this._viewChanged();
  }

  // The frustum that shows the framed view whole at zoom 1 in the canvas's current aspect.
  _fitFrustum() {
    const { width, height } = this._viewSize;
    const fit = frameExtent(this._frameSize.width, this._frameSize.height, width / height, FRAME_MARGIN);
    Object.assign(this._camera, { left: -fit.halfWidth, right: fit.halfWidth, top: fit.halfHeight, bottom: -fit.halfHeight });
    this._camera.updateProjectionMatrix();
  }

  _resize({ width, height }) {
    if (width <= 0 || height <= 0) return;  // hidden: keep the last size
    this._viewSize = { width, height };
    this._renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this._renderer.setSize(width, height, false);  // CSS sizes the canvas; we follow it
    if (this._frameSize) this._fitFrustum();
    this._viewChanged();
  }

  // --- the front-view plane ----------------------------------------------------------------

  // Body mm (x, y) in the front-view plane (z = 0) -> CSS pixels from the canvas's top-left, by the
  // camera as it is now (zoom and pan included).
  bodyToScreen([x, y]) {
    this._camera.updateMatrixWorld();
    const ndc = new THREE.Vector3(x / MM_PER_M, y / MM_PER_M, 0).project(this._camera);
    return ndcToCss(ndc.x, ndc.y, this._viewSize.width, this._viewSize.height);
  }

  // CSS pixels -> body mm (x, y): where the pixel's line of sight meets the front-view plane; null
  // when the view is edge-on to it (the side view).
  screenToBody([px, py]) {
    this._camera.updateMatrixWorld();
    const [nx, ny] = cssToNdc(px, py, this._viewSize.width, this._viewSize.height);
    const raycaster = new THREE.Raycaster();
    raycaster.setFromCamera(new THREE.Vector2(nx, ny), this._camera);
    const edgeOn = Math.abs(raycaster.ray.direction.z) < EDGE_ON;
    const hit = edgeOn ? null : raycaster.ray.intersectPlane(FRONT_PLANE, new THREE.Vector3());
    return hit ? [hit.x * MM_PER_M, hit.y * MM_PER_M] : null;
  }

  partExtentAt(part, yMm) {
    const points = this._body?.parts.get(part);
    return points ? extentAt(points, yMm, PART_TOLERANCE_MM) : null;
  }

  bodyBoundsMm() {
    if (!this._body) return null;
    const { min, max } = this._body.bounds;
    return boxToMm({ min: min.toArray(), max: max.toArray() });
  }

  // `callback()` runs after each frame that follows a camera change (so at most once a frame);
  // returns a function that unsubscribes it.
  onViewChange(callback) {
    this._listeners.add(callback);
    return () => this._listeners.delete(callback);
  }

  // --- rendering ---------------------------------------------------------------------------

  get frames() {
    return this._frames;
  }

  stats() {
    const triangles = this._models().reduce((sum, model) => sum + model.triangles, 0);
    return { triangles, garments: this._garments.size, renderer: this._rendererName };
  }

  _viewChanged() {
    this._notifyView = true;
    this._requestRender();
  }

  _requestRender() {
    if (this._frameRequest || this._disposed) return;
    this._frameRequest = requestAnimationFrame(() => this._render());
  }

  _render() {
    this._frameRequest = 0;
    this._renderer.render(this._scene, this._camera);
    this._frames++;
    if (!this._notifyView) return;
    this._notifyView = false;
    for (const listener of this._listeners) listener();
  }

  dispose() {
    this._disposed = true;
    this.clear();
    cancelAnimationFrame(this._frameRequest);
    this._frameRequest = 0;
    this._resizeObserver.disconnect();
    this._canvas.removeEventListener('webglcontextrestored', this._onContextRestored);
    this._listenOn(this._canvas);  // so that disconnecting clears only our own canvas's touch-action
    this._controls.dispose();
    this._listeners.clear();
    this._renderer.dispose();
  }
}

// What is wrong with a glb's 12-byte header (magic, version, length), or null.
function glbProblem(data) {
  if (!(data instanceof ArrayBuffer) || data.byteLength < 12) return 'not a glTF binary';
  const header = new DataView(data);
  if (header.getUint32(0, true) !== GLB_MAGIC) return 'not a glTF binary';
  const length = header.getUint32(8, true);
  return length === data.byteLength ? null : `${data.byteLength} bytes where the header says ${length} (cut short?)`;
}

// The colour a garment's glb gives it (its first material's), or a neutral grey.
function glbColour(gltfScene) {
  let colour = null;
  gltfScene.traverse((node) => { if (!colour && node.isMesh && node.material.color) colour = node.material.color.clone(); });
  return colour ?? new THREE.Color(0x9a9a9a);
}

// The GPU's name, unmasked where the browser allows it.
// Whether this browser draws WebGL on the CPU (no GPU: SwiftShader, llvmpipe). There,
// multisampling costs about as much again per frame as the drawing, so the view goes without it.
function softwareGl() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return false;
  const software = /swiftshader|llvmpipe|softpipe|software/i.test(rendererName(gl));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return software;
}

function rendererName(gl) {
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER);
}
