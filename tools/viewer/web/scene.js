// SPDX-License-Identifier: MIT
// The 3D scene of the viewer: DRACO3 from the model's collision primitives, footsteps, CoM, forces, obstacles.
import * as THREE from 'three';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);  // the robot's world is z-up

const BACKGROUND = 0xdfe6ee;
const FOOT = { x: 0.22, y: 0.10, z: 0.009 };  // DRACO3's sole box [m]
const WEIGHT_N = 39.15 * 9.81;
const FORCE_ARROW_M = 0.6;  // arrow length of the robot's whole weight

function Euler(rpy) { return new THREE.Euler(rpy[0], rpy[1], rpy[2], 'ZYX'); }  // URDF rpy: R = Rz Ry Rx

function Lambert(color, extra = {}) { return new THREE.MeshLambertMaterial({ color, ...extra }); }

function PrimitiveMesh(shape, material) {
  let g;
  if (shape.type === 'box') g = new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]);
  else if (shape.type === 'sphere') g = new THREE.SphereGeometry(shape.size[0], 14, 9);
  else {
    g = new THREE.CylinderGeometry(shape.size[0], shape.size[0], shape.size[1], 14);
    g.rotateX(Math.PI / 2);  // URDF cylinders lie along z, three's along y
  }
  const m = new THREE.Mesh(g, material);
  m.position.fromArray(shape.xyz);
  m.rotation.copy(Euler(shape.rpy));
  return m;
}

/// DRACO3 as a tree of groups, one per link, with a rotating group per revolute joint: link -> joint origin
/// (URDF xyz rpy, fixed) -> joint rotation (angle about the URDF axis) -> child link.
/// qMap: for each model joint the index of the frame's q that drives it (-1: nominal); qUnit: rad per q unit.
class Robot {
  constructor(model, nominalQ, qMap, qUnit) {
    this.root = new THREE.Group();
    this.joints = [];  // in model.joint_names order: {name, group, axis}
    this.footMeshes = [];
    this.nominalQ = nominalQ;
    this.qMap = qMap || [];
    this.qUnit = qUnit || 1;
    this.angles = nominalQ.slice();  // the angles drawn [rad], model.joint_names order
    const mats = { l: Lambert(0x6f8fc0), r: Lambert(0xc07a6f), c: Lambert(0x9aa3ad) };
    const links = {};
    for (const link of model.links) {
      const g = new THREE.Group();
      g.name = link.name;
      const mat = link.name.startsWith('l_') ? mats.l : link.name.startsWith('r_') ? mats.r : mats.c;
      for (const c of link.collisions) {
        const mesh = PrimitiveMesh(c, mat);
        g.add(mesh);
        if (link.name.endsWith('ankle_ie_link') && c.type === 'box') this.footMeshes.push(mesh);
      }
      links[link.name] = g;
    }
    const byName = {};
    for (const j of model.joints) {
      const origin = new THREE.Group();
      origin.position.fromArray(j.xyz);
      origin.rotation.copy(Euler(j.rpy));
      const rot = new THREE.Group();
      origin.add(rot);
      rot.add(links[j.child]);
      links[j.parent].add(origin);
      byName[j.name] = { name: j.name, group: rot, axis: new THREE.Vector3().fromArray(j.axis).normalize() };
    }
    this.joints = model.joint_names.map((n) => byName[n]);
    this.root.add(links[model.root]);
  }

  /// Base pose [x y z roll pitch yaw] and joint positions (the flight log's, mapped by qMap; null: the nominal
  /// posture, with the feet drawn apart at the logged soles; a null entry: that joint's nominal angle).
  Set(base, q) {
    this.root.position.set(base[0], base[1], base[2]);
    this.root.rotation.copy(Euler(base.slice(3)));
    this.joints.forEach((j, i) => {
      const k = q ? this.qMap[i] : -1;
      const v = k !== undefined && k >= 0 && q[k] !== null && q[k] !== undefined ? q[k] * this.qUnit : this.nominalQ[i];
      this.angles[i] = v;
      j.group.quaternion.setFromAxisAngle(j.axis, v);
    });
    for (const m of this.footMeshes) m.visible = !!q;
  }

  /// {joint name: angle drawn [rad]} (for the tests).
  Angles() { return Object.fromEntries(this.joints.map((j, i) => [j.name, this.angles[i]])); }
}

function FootBox(material) { return new THREE.Mesh(new THREE.BoxGeometry(FOOT.x, FOOT.y, FOOT.z), material); }

function Footprint(step, material, edges) {
  const g = new THREE.BoxGeometry(FOOT.x, FOOT.y, 0.003);
  const m = edges ? new THREE.LineSegments(new THREE.EdgesGeometry(g), material) : new THREE.Mesh(g, material);
  m.position.set(step.xyz[0], step.xyz[1], step.xyz[2] + 0.002);
  m.rotation.set(0, 0, step.yaw);
  return m;
}

function Polyline(points, color, dashed = false) {
  const g = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
  const mat = dashed ? new THREE.LineDashedMaterial({ color, dashSize: 0.05, gapSize: 0.04 })
    : new THREE.LineBasicMaterial({ color });
  const line = new THREE.Line(g, mat);
  if (dashed) line.computeLineDistances();
  return line;
}

function ObstacleMesh(shape, material) {
  const s = shape ? shape.size : [0.3, 0, 0];
  const kind = shape ? shape.shape : 'sphere';
  let g;
  if (kind === 'sphere') g = new THREE.SphereGeometry(s[0], 20, 14);
  else if (kind === 'cylinder') { g = new THREE.CylinderGeometry(s[0], s[0], s[1], 20); g.rotateX(Math.PI / 2); }
  else g = new THREE.BoxGeometry(2 * s[0], 2 * s[1], 2 * s[2]);
  return new THREE.Mesh(g, material);
}

/// Everything drawn: built from a replay header, updated per frame.
export class StriderScene {
  constructor(canvas) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 100);
    this.camera.up.set(0, 0, 1);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(12, 24, 0x9aa7b4, 0xbcc6d0);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(2, 0, 0);
    this.scene.add(grid);
    this.layers = {};
  }

  Layer(name) {
    if (!this.layers[name]) {
      this.layers[name] = new THREE.Group();
      this.scene.add(this.layers[name]);
    }
    return this.layers[name];
  }

  SetLayerVisible(name, on) { this.Layer(name).visible = on; }

  /// Builds the static parts from a replay or live header (and the frames when they are known in advance).
  Build(header, frames) {
    this.header = header;
    this.robot = new Robot(header.model, header.nominal_q, header.q_map, header.q_unit);
    this.Layer('robot').add(this.robot.root);
    const footMat = [Lambert(0x4f6fa0), Lambert(0xa05a4f)];
    this.feet = [FootBox(footMat[0]), FootBox(footMat[1])];
    this.Layer('robot').add(this.feet[0], this.feet[1]);

    // Footsteps: nominal (outlines), planned (translucent), actual (appear at touchdown).
    const fs = header.footsteps || { nominal: [], planned: [], actual: [] };
    const nomMat = new THREE.LineBasicMaterial({ color: 0x555555 });
    for (const s of fs.nominal) this.Layer('nominal').add(Footprint(s, nomMat, true));
    const planMat = [Lambert(0x2f6fd0, { transparent: true, opacity: 0.45 }),
      Lambert(0xd0452f, { transparent: true, opacity: 0.45 })];
    for (const s of fs.planned) this.Layer('planned').add(Footprint(s, planMat[s.foot], false));
    const actMat = [Lambert(0x1b3566), Lambert(0x66251b)];
    this.actual = fs.actual.map((s) => {
      const m = Footprint(s, actMat[s.foot], false);
      m.position.z += 0.003;
      m.userData.t = s.t_touchdown;
      this.Layer('actual').add(m);
      return m;
    });

    // CoM (black) and its MPC reference (green), with their paths when the frames are known.
    this.com = new THREE.Mesh(new THREE.SphereGeometry(0.035, 12, 8), Lambert(0x111111));
    this.comRef = new THREE.Mesh(new THREE.SphereGeometry(0.03, 12, 8), Lambert(0x1e9e3e));
    this.Layer('com').add(this.com, this.comRef);
    if (frames && frames.length > 1) {
      this.Layer('com').add(Polyline(frames.map((f) => f.com), 0x111111));
      this.Layer('com').add(Polyline(frames.map((f) => f.com_ref), 0x1e9e3e, true));
    }

    // Contact forces.
    this.arrows = [0, 1].map(() => {
      const a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.3, 0xe0a000, 0.06, 0.04);
      this.Layer('forces').add(a);
      return a;
    });

    // Obstacles, their logged paths and predicted paths.
    const obsMat = Lambert(0xe8902a);
    const shapes = header.obstacle_shapes || [];
    const nObs = Math.max(shapes.length, ...(frames || []).map((f) => f.obstacles.length), 0);
    this.obstacles = [];
    this.predictions = [];
    for (let i = 0; i < nObs; ++i) {
      const m = ObstacleMesh(shapes[i], obsMat);
      m.visible = false;
      this.Layer('obstacles').add(m);
      this.obstacles.push(m);
      const pts = (frames || []).filter((f) => f.obstacles[i]).map((f) => f.obstacles[i]);
      if (pts.length > 1) this.Layer('obstacles').add(Polyline(pts, 0x8a5a20));
      const pred = Polyline([[0, 0, 0], [0, 0, 0]], 0xd02020, true);
      pred.frustumCulled = false;
      this.Layer('prediction').add(pred);
      this.predictions.push(pred);
    }
  }

  /// Draws one frame; velocities: per obstacle [vx vy vz] for its predicted path, or null.
  Update(frame, velocities) {
    this.robot.Set(frame.base, frame.q);
    const showFeet = !frame.q;
    // Live telemetry has no feet, CoM or forces (null): those are hidden, not drawn at a made-up place.
    this.feet.forEach((f, i) => {
      const p = frame.feet && frame.feet[i];
      f.visible = showFeet && !!p;
      if (!p) return;
      f.position.set(p[0], p[1], p[2] + FOOT.z / 2);
      f.rotation.set(0, 0, frame.base[5]);
    });
    for (const m of this.actual) m.visible = m.userData.t <= frame.t;
    this.com.visible = !!frame.com;
    this.comRef.visible = !!frame.com_ref;
    if (frame.com) this.com.position.fromArray(frame.com);
    if (frame.com_ref) this.comRef.position.fromArray(frame.com_ref);
    if (frame.live) this.UpdateLive(frame.live);
    frame.fz.forEach((fz, i) => {
      const a = this.arrows[i];
      a.visible = fz !== null && fz > 5 && !!frame.feet;
      if (a.visible) {
        a.position.fromArray(frame.feet[i]);
        a.setLength(Math.max(0.08, FORCE_ARROW_M * fz / WEIGHT_N), 0.06, 0.04);
      }
    });
    this.obstacles.forEach((m, i) => {
      const p = frame.obstacles[i];
      m.visible = !!p;
      const pred = this.predictions[i];
      pred.visible = !!p && !!velocities && !!velocities[i];
      if (!p) return;
      m.position.fromArray(p);
      if (pred.visible) {
        const h = this.header.prediction_horizon_s;
        const v = velocities[i];
        const pos = pred.geometry.attributes.position;
        pos.setXYZ(0, p[0], p[1], p[2]);
        pos.setXYZ(1, p[0] + v[0] * h, p[1] + v[1] * h, p[2] + v[2] * h);
        pos.needsUpdate = true;
        pred.computeLineDistances();
      }
    });
  }

  /// Live: the robot's next footsteps and the verified obstacle sets (shapes can change from set to set).
  UpdateLive(live) {
    const stepsKey = JSON.stringify(live.footsteps);
    if (stepsKey !== this.liveStepsKey) {
      this.liveStepsKey = stepsKey;
      for (const m of this.liveSteps || []) { this.Layer('planned').remove(m); m.geometry.dispose(); }
      this.livePlanMat = this.livePlanMat || [Lambert(0x2f6fd0, { transparent: true, opacity: 0.45 }),
        Lambert(0xd0452f, { transparent: true, opacity: 0.45 })];
      this.liveSteps = live.footsteps.map((s) => Footprint(s, this.livePlanMat[s.foot], false));
      for (const m of this.liveSteps) this.Layer('planned').add(m);
    }
    this.liveObstacleMat = this.liveObstacleMat || Lambert(0xe8902a);
    this.liveObstacles = this.liveObstacles || [];
    live.obstacles_shown.forEach((o, i) => {
      const key = o.shape + o.size.join(',');
      let m = this.liveObstacles[i];
      if (!m || m.userData.key !== key) {
        if (m) { this.Layer('obstacles').remove(m); m.geometry.dispose(); }
        m = ObstacleMesh(o, this.liveObstacleMat);
        m.userData.key = key;
        this.Layer('obstacles').add(m);
        this.liveObstacles[i] = m;
      }
      m.visible = true;
      m.position.fromArray(o.position);
    });
    for (let i = live.obstacles_shown.length; i < this.liveObstacles.length; ++i) this.liveObstacles[i].visible = false;
  }

  Resize(w, h) {
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  Render() { this.renderer.render(this.scene, this.camera); }

  /// Screen rectangle {x0 y0 x1 y1} (CSS pixels of the canvas) of an object's bounding box, for the tests.
  ScreenBox(object) {
    const box = new THREE.Box3().setFromObject(object);
    const r = this.renderer.domElement.getBoundingClientRect();
    const out = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
    for (let k = 0; k < 8; ++k) {
      const v = new THREE.Vector3(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y,
        k & 4 ? box.max.z : box.min.z).project(this.camera);
      const x = r.left + (v.x + 1) / 2 * r.width, y = r.top + (1 - v.y) / 2 * r.height;
      out.x0 = Math.min(out.x0, x); out.x1 = Math.max(out.x1, x);
      out.y0 = Math.min(out.y0, y); out.y1 = Math.max(out.y1, y);
    }
    return out;
  }
}
