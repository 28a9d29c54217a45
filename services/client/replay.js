// The replay of one manoeuvre (services/client/replay_page.h; docs/replay.md): the scene from the page's
// data, the arm posed by three.js's own forward kinematics (the model's joint frames turned by the
// file's joint angles, composed by the scene graph), and the state published for tests and readers.
(function () {
  "use strict";
  const replay = window.spingraspReplay;
  const $ = function (id) { return document.getElementById(id); };
  const PHASES = { 1: "approach", 2: "tracking", 3: "stabilisation" };
  const BACKGROUND = 0x0b1020;
  let current = null;  // what publish() reports once the scene exists

  function publish() {
    const state = { ready: replay.ready, error: replay.error, console: replay.console };
    if (current) Object.assign(state, current());
    $("replay-state").textContent = JSON.stringify(state);
    document.body.setAttribute("data-ready", replay.ready ? "1" : "0");
  }
  function fail(message) {
    replay.error = message;
    const box = $("error");
    box.textContent = "The replay cannot be shown: " + message;
    box.hidden = false;
    publish();
  }

  let data;
  try {
    data = JSON.parse($("replay-data").textContent);
  } catch (e) {
    fail("its data does not parse: " + e.message);
    return;
  }
  if (typeof THREE === "undefined") {
    fail("three.js did not load");
    return;
  }
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    fail("this browser gives no WebGL context (" + e.message + ")");
    return;
  }
  $("view").appendChild(renderer.domElement);

  const S = data.samples, count = S.t.length, joints = S.q.length / count;
  // Poses travel as [px, py, pz, qw, qx, qy, qz]; THREE.Quaternion takes x, y, z, w.
  function setPose(object, a, i) {
    const k = 7 * (i || 0);
    object.position.set(a[k], a[k + 1], a[k + 2]);
    object.quaternion.set(a[k + 4], a[k + 5], a[k + 6], a[k + 3]);
  }
  function frameOf(object) {
    const e = object.matrixWorld.elements;  // column-major
    return { p: [e[12], e[13], e[14]], x: [e[0], e[1], e[2]], y: [e[4], e[5], e[6]], z: [e[8], e[9], e[10]] };
  }

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  scene.add(new THREE.AmbientLight(0xffffff, 0.5));
  const sun = new THREE.DirectionalLight(0xffffff, 0.8);
  sun.position.set(-4, -6, 9);
  scene.add(sun);
  scene.add(new THREE.AxesHelper(0.5));  // the orbital frame O

  const COLOURS = [["servicer_bus", 0xc9a227], ["servicer_wing", 0x3a5fb8], ["gripper", 0xe07a2f],
                   ["arm_link", 0xc3c8d2], ["target_bus", 0x9aa0a8], ["target_panel", 0x2a4a9a],
                   ["target_ring", 0x4fbf73]];
  function colourOf(name) {
    for (const [prefix, colour] of COLOURS) if (name.indexOf(prefix) === 0) return colour;
    return 0x888888;
  }
  // Boxes take full sides; capsules are a cylinder along local z with hemispherical caps.
  function shapeMesh(shape) {
    const material = new THREE.MeshLambertMaterial({ color: colourOf(shape.name) });
    const group = new THREE.Group();
    if (shape.box) {
      group.add(new THREE.Mesh(new THREE.BoxBufferGeometry(shape.box[0], shape.box[1], shape.box[2]), material));
    } else {
      const r = shape.capsule[0], length = shape.capsule[1];
      const cylinder = new THREE.Mesh(new THREE.CylinderBufferGeometry(r, r, length, 24), material);
      cylinder.rotation.x = Math.PI / 2;  // three.js cylinders run along y
      group.add(cylinder);
      for (const end of [-1, 1]) {
        const cap = new THREE.Mesh(new THREE.SphereBufferGeometry(r, 24, 12), material);
        cap.position.z = end * length / 2;
        group.add(cap);
      }
    }
    setPose(group, shape.X_BG);
    group.name = shape.name;
    return group;
  }

  // The Servicer: the base from the file's pose, every joint a fixed placement and a turn about its axis.
  const bodies = data.robot.bodies;
  const links = [new THREE.Group()], turns = [null];
  scene.add(links[0]);
  for (let i = 1; i < bodies.length; ++i) {
    const placement = new THREE.Group();
    setPose(placement, bodies[i].X_PJ);
    links[bodies[i].parent].add(placement);
    const link = new THREE.Group();
    placement.add(link);
    links.push(link);
    turns.push(new THREE.Vector3().fromArray(bodies[i].axis));
  }
  const tool = new THREE.Group();
  setPose(tool, data.robot.tool.X_BF);
  links[data.robot.tool.body].add(tool);
  tool.add(new THREE.AxesHelper(0.25));

  // The Target placed from the file's grasp frame (its predicted motion, held in the stabilisation).
  const grasp = new THREE.Group();
  grasp.add(new THREE.AxesHelper(0.35));
  scene.add(grasp);
  const targetAtGrasp = new THREE.Group();
  const target = new THREE.Group();
  setPose(target, data.X_GT);
  targetAtGrasp.add(target);
  scene.add(targetAtGrasp);
  for (const shape of data.shapes) (shape.body < 0 ? target : links[shape.body]).add(shapeMesh(shape));

  // The tool's path over the whole manoeuvre, the least-distance pair's witness segment.
  const trail = new Float32Array(3 * count);
  for (let i = 0; i < count; ++i) for (let k = 0; k < 3; ++k) trail[3 * i + k] = S.ee[7 * i + k];
  const trailGeometry = new THREE.BufferGeometry();
  trailGeometry.setAttribute("position", new THREE.BufferAttribute(trail, 3));
  scene.add(new THREE.Line(trailGeometry, new THREE.LineBasicMaterial({ color: 0x7f8aa8 })));
  const segmentGeometry = new THREE.BufferGeometry();
  segmentGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(6), 3));
  const segment = new THREE.Group();
  segment.add(new THREE.Line(segmentGeometry, new THREE.LineBasicMaterial({ color: 0xff3df0 })));
  const ends = [0, 1].map(function () {
    const m = new THREE.Mesh(new THREE.SphereBufferGeometry(0.02, 12, 8), new THREE.MeshBasicMaterial({ color: 0xff3df0 }));
    segment.add(m);
    return m;
  });
  scene.add(segment);

  // Phase 0, where the file's approach starts away from the Observation Point: the straight path to the
  // mating point (the Servicer's attitude is fixed over it).
  const op = new THREE.Vector3(data.observation_point[0], 0, data.observation_point[1]);
  const mp = new THREE.Vector3(S.base[0], S.base[1], S.base[2]);
  const matingManoeuvre = op.distanceTo(mp) > 1e-9;
  if (matingManoeuvre) {
    const path = new THREE.Line(new THREE.BufferGeometry().setFromPoints([op, mp]),
                                new THREE.LineDashedMaterial({ color: 0xffd27a, dashSize: 0.05, gapSize: 0.04 }));
    path.computeLineDistances();
    scene.add(path);
  }

  // Base rotation so far: the largest turn from the start up to each sample.
  const maxTurn = new Float64Array(count);
  for (let i = 0; i < count; ++i) maxTurn[i] = Math.max(i ? maxTurn[i - 1] : 0, S.turn_deg[i]);
  let graspIndex = -1;
  for (let i = 0; i < count; ++i) if (S.phase[i] === 2) graspIndex = i;  // the tracking's last row

  // Camera: orbits the middle of the scene at t = 0; drag turns, the wheel zooms.
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 500);
  camera.up.set(0, 0, 1);
  const bounds = new THREE.Box3().setFromObject(scene);
  const centre = bounds.getCenter(new THREE.Vector3());
  const orbit = { azimuth: 0.55, elevation: 0.32, distance: 0.8 * bounds.getSize(new THREE.Vector3()).length() };
  function placeCamera() {
    const c = Math.cos(orbit.elevation);
    camera.position.set(centre.x + orbit.distance * c * Math.sin(orbit.azimuth),
                        centre.y - orbit.distance * c * Math.cos(orbit.azimuth),
                        centre.z + orbit.distance * Math.sin(orbit.elevation));
    camera.lookAt(centre);
  }
  function resize() {
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(window.innerWidth, window.innerHeight);
    camera.aspect = window.innerWidth / Math.max(1, window.innerHeight);
    camera.updateProjectionMatrix();
  }
  let drag = null;
  renderer.domElement.addEventListener("pointerdown", function (e) { drag = { x: e.clientX, y: e.clientY }; });
  window.addEventListener("pointerup", function () { drag = null; });
  window.addEventListener("pointermove", function (e) {
    if (!drag) return;
    orbit.azimuth -= 0.006 * (e.clientX - drag.x);
    orbit.elevation = Math.max(-1.5, Math.min(1.5, orbit.elevation + 0.006 * (e.clientY - drag.y)));
    drag = { x: e.clientX, y: e.clientY };
    draw();
  });
  renderer.domElement.addEventListener("wheel", function (e) {
    e.preventDefault();
    orbit.distance *= Math.exp(0.001 * e.deltaY);
    draw();
  }, { passive: false });
  window.addEventListener("resize", function () { resize(); draw(); });

  const esc = function (text) {
    return String(text).replace(/[&<>"]/g, function (c) { return { "&": "&amp;", "<": "&lt;", ">": "&gt;", "\"": "&quot;" }[c]; });
  };
  const fixed = function (v, digits) { return Number(v).toFixed(digits); };
  const tEnd = S.t[count - 1];
  const mm = function (metres) { return fixed(1000 * metres, 3) + " mm"; };
  function hud(i) {
    const pair = S.pair[i] >= 0 ? data.pair_names[S.pair[i]] : "";
    const gap = tool.getWorldPosition(new THREE.Vector3()).distanceTo(grasp.position);
    const lines = [
      "<b>t = " + fixed(S.t[i], 2) + " s</b> of " + fixed(tEnd, 2) + " s, phase <b>" + PHASES[S.phase[i]] + "</b>" +
        (graspIndex >= 0 ? " <span class=dim>(grasp at " + fixed(S.t[graspIndex], 2) + " s)</span>" : ""),
      pair ? "least signed distance <b>" + fixed(S.distance[i], 4) + " m</b> " + esc(pair.replace("-", " / ")) +
        " <span class=dim>(magenta segment)</span>" : "least signed distance: no pair at this sample",
      "base rotation <b>" + fixed(S.turn_deg[i], 2) + " deg</b> from its start, at most " +
        fixed(maxTurn[i], 2) + " deg so far",
      "tool frame to grasp frame <b>" + (gap < 0.1 ? mm(gap) : fixed(gap, 3) + " m") + "</b>" +
        " <span class=dim>(tolerance at the grasp " + mm(data.tolerance.position) + ")</span>",
      "<span class=dim>" + esc(data.source) + "; scenario " + esc(data.scenario) +
        (matingManoeuvre ? "; approach from the mating point (" + fixed(mp.x, 3) + ", " + fixed(mp.z, 3) +
          ") m, phase 0 dashed" : "") + "</span>",
    ];
    for (const c of data.comments.slice(2)) lines.push("<span class=dim>" + esc(c) + "</span>");
    $("hud").innerHTML = lines.join("<br>");
    $("clock").textContent = fixed(S.t[i], 2) + " s";
  }
  $("legend").innerHTML = [["Servicer bus", 0xc9a227], ["wings", 0x3a5fb8], ["arm", 0xc3c8d2],
                           ["gripper", 0xe07a2f], ["Target bus", 0x9aa0a8], ["panels", 0x2a4a9a], ["ring", 0x4fbf73],
                           ["least distance", 0xff3df0], ["tool path", 0x7f8aa8]].map(function (entry) {
    return "<span class=swatch style=\"background:#" + entry[1].toString(16).padStart(6, "0") + "\"></span>" + entry[0];
  }).join("<br>") + "<br><span class=dim>axes: x red, y green, z blue;<br>small: tool frame, large: grasp frame</span>";

  let index = 0;
  function pose(i) {
    index = i;
    setPose(links[0], S.base, i);
    for (let j = 1; j <= joints; ++j) links[j].quaternion.setFromAxisAngle(turns[j], S.q[joints * i + j - 1]);
    setPose(grasp, S.grasp, i);
    setPose(targetAtGrasp, S.grasp, i);
    segment.visible = S.pair[i] >= 0;
    if (segment.visible) {
      const s = S.segment.slice(6 * i, 6 * i + 6);
      segmentGeometry.attributes.position.array.set(s);
      segmentGeometry.attributes.position.needsUpdate = true;
      ends[0].position.set(s[0], s[1], s[2]);
      ends[1].position.set(s[3], s[4], s[5]);
    }
    scene.updateMatrixWorld(true);
  }
  function draw() {
    placeCamera();
    renderer.render(scene, camera);
  }
  function show(i) {
    pose(i);
    hud(i);
    $("slider").value = String(i);
    draw();
    publish();
  }
  // The sample nearest to time t.
  function indexAt(t) {
    let lo = 0, hi = count - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (S.t[mid] <= t) lo = mid; else hi = mid;
    }
    return Math.abs(S.t[hi] - t) < Math.abs(S.t[lo] - t) ? hi : lo;
  }
  // Pixels of the drawing buffer that are not the background: the proof that something was drawn.
  function paintedPixels() {
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight, px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const bg = new THREE.Color(BACKGROUND);
    const r = Math.round(255 * bg.r), g = Math.round(255 * bg.g), b = Math.round(255 * bg.b);
    let painted = 0;
    for (let k = 0; k < px.length; k += 4) {
      if (Math.abs(px[k] - r) + Math.abs(px[k + 1] - g) + Math.abs(px[k + 2] - b) > 6) ++painted;
    }
    return { painted: painted, of: w * h };
  }

  let playing = false, speed = 1, clock = 0, last = 0;
  function setPlaying(on) {
    playing = on;
    $("play").textContent = on ? "Pause" : "Play";
    if (on) {
      if (index >= count - 1) index = 0;
      clock = S.t[index];
      last = performance.now();
      requestAnimationFrame(tick);
    }
  }
  function tick(now) {
    if (!playing) return;
    clock += speed * (now - last) / 1000;
    last = now;
    if (clock >= tEnd) setPlaying(false);
    show(indexAt(Math.min(clock, tEnd)));
    if (playing) requestAnimationFrame(tick);
  }
  $("play").addEventListener("click", function () { setPlaying(!playing); });
  $("speed").addEventListener("change", function (e) { speed = Number(e.target.value); });
  $("slider").max = String(count - 1);
  $("slider").addEventListener("input", function (e) { setPlaying(false); show(Number(e.target.value)); });
  window.addEventListener("keydown", function (e) {
    if (e.key === " ") { e.preventDefault(); setPlaying(!playing); }
  });

  let pixels = { painted: 0, of: 0 };
  current = function () {
    const pair = S.pair[index];
    return {
      sample: index, samples: count, t: S.t[index], phase: S.phase[index], phase_name: PHASES[S.phase[index]],
      t_grasp: graspIndex >= 0 ? S.t[graspIndex] : null, tolerance: data.tolerance,
      tool: frameOf(tool), grasp: frameOf(grasp),
      least: { distance: S.distance[index], pair: pair >= 0 ? data.pair_names[pair] : null,
               segment: pair >= 0 ? S.segment.slice(6 * index, 6 * index + 6) : null },
      base_turn_deg: S.turn_deg[index], max_base_turn_deg: maxTurn[index],
      painted_pixels: pixels.painted, canvas_pixels: pixels.of,
    };
  };
  replay.setTime = function (t) { setPlaying(false); show(indexAt(t)); return replay.state(); };
  replay.state = function () { return JSON.parse($("replay-state").textContent); };

  // #t=SECONDS opens the page paused at that time; otherwise it plays from the start.
  const at = /(?:^#|&)t=([-+0-9.eE]+)/.exec(window.location.hash);
  resize();
  show(at ? indexAt(Number(at[1])) : 0);
  pixels = paintedPixels();
  replay.ready = true;
  publish();
  if (!at) setPlaying(true);
})();
