// sdflang watch: draws the served scene in WebGL2 as Shadertoy does, swaps programs on every
// build pushed over /events, shows errors over the last good picture, and sets the scene's
// params from sliders (uniforms: moving one compiles nothing).
"use strict";
(function () {
  const canvas = document.getElementById("view");
  const overlay = document.getElementById("overlay");
  const gl = canvas.getContext("webgl2", {antialias: false, preserveDrawingBuffer: true, premultipliedAlpha: false});
  const state = {
    scene: null,       // the build being drawn (as /scene.json gives it)
    program: null,     // its WebGL program and uniform locations
    version: 0,        // the version drawn
    latest: 0,         // the latest version received
    params: {},        // param name -> slider value
    view: "color",
    paused: false, time: 0, start: performance.now(), last: performance.now(), frame: 0,
    mouse: [0, 0, 0, 0], dragging: false, scale: 1,
    compiles: 0,       // programs the browser compiled
    drawn: {},         // version -> Date.now() when its first frame was finished
    received: {},      // version -> Date.now() when its build arrived
    compiled: {},      // version -> Date.now() when its program was ready
    overlay: "",
    fps: 0,
  };
  window.sdfWatch = state;
  if (!gl) { show("WebGL2 is not available in this browser"); return; }

  function show(text) { state.overlay = text; overlay.textContent = text; overlay.hidden = !text; }

  // --- programs -------------------------------------------------------------------------------

  function compile(type, source) {
    const shader = gl.createShader(type);
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    if (gl.getShaderParameter(shader, gl.COMPILE_STATUS)) return {shader: shader};
    const log = gl.getShaderInfoLog(shader) || "";
    gl.deleteShader(shader);
    return {log: log};
  }

  function fragmentFor(scene, view) {
    const id = scene.views.indexOf(view);
    const source = scene.program.fragment;
    return id > 0 ? source.replace(scene.view_define, "#define SDF_VIEW " + id) : source;
  }

  function makeProgram(scene, view) {
    const vertex = compile(gl.VERTEX_SHADER, scene.program.vertex);
    const fragment = compile(gl.FRAGMENT_SHADER, fragmentFor(scene, view));
    if (!vertex.shader || !fragment.shader) return {log: (vertex.log || "") + (fragment.log || "")};
    const program = gl.createProgram();
    gl.attachShader(program, vertex.shader);
    gl.attachShader(program, fragment.shader);
    gl.bindAttribLocation(program, 0, "position");
    gl.linkProgram(program);
    gl.deleteShader(vertex.shader);
    gl.deleteShader(fragment.shader);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
      const log = gl.getProgramInfoLog(program) || "";
      gl.deleteProgram(program);
      return {log: log};
    }
    const locations = {};
    const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
    for (let i = 0; i < count; i++) {
      const name = gl.getActiveUniform(program, i).name.replace(/\[0\]$/, "");
      locations[name] = gl.getUniformLocation(program, name);
    }
    return {program: program, locations: locations};
  }

  function reportGlslError(scene, log) {
    fetch("/glsl-error", {method: "POST", headers: {"Content-Type": "application/json"},
                          body: JSON.stringify({version: scene.version, log: log, view: state.view})})
      .then(r => r.ok ? r.json() : {formatted: []})
      .then(answer => show("the browser's GLSL compiler rejected build " + scene.version +
                           " (a bug in sdflang; the last good picture keeps running):\n\n" +
                           (answer.formatted.length ? answer.formatted.join("\n") : log)));
  }

  // Draw ``scene`` from now on; false (and the error shown) when the browser rejects its shader.
  function install(scene) {
    const made = makeProgram(scene, state.view);
    if (!made.program) { reportGlslError(scene, made.log); return false; }
    if (state.program) gl.deleteProgram(state.program.program);
    state.program = made;
    state.scene = scene;
    state.version = scene.version;
    state.compiles += 1;
    if (!(scene.version in state.compiled)) state.compiled[scene.version] = Date.now();
    sliders(scene.params);
    views(scene.views);
    return true;
  }

  function receive(doc) {
    if (doc.version <= state.latest) return;
    state.latest = doc.version;
    state.received[doc.version] = Date.now();
    if (!doc.ok) {
      show(doc.formatted.join("\n") + "\n\n(the last good picture keeps running)");
      if (!state.program && doc.last_good) install(doc.last_good);
      return;
    }
    if (install(doc)) show("");
  }

  // --- sliders and menus ----------------------------------------------------------------------

  function sliders(params) {
    const box = document.getElementById("params");
    const key = JSON.stringify(params.map(p => [p.name, p.low, p.high, p.step]));
    if (box.dataset.key === key) return;
    box.dataset.key = key;
    box.textContent = "";
    const kept = {};
    for (const p of params) {
      const old = state.params[p.name];
      const value = old !== undefined && old >= p.low && old <= p.high ? old : p.value;
      kept[p.name] = value;
      const label = document.createElement("label");
      const input = document.createElement("input");
      const shown = document.createElement("span");
      input.type = "range";
      input.min = p.low; input.max = p.high;
      input.step = p.step || "any";
      input.value = value;
      input.dataset.param = p.name;
      shown.textContent = Number(value).toPrecision(4);
      input.addEventListener("input", () => {
        state.params[p.name] = parseFloat(input.value);
        shown.textContent = Number(input.value).toPrecision(4);
      });
      label.append(p.name, input, shown);
      box.append(label);
    }
    state.params = kept;
  }

  function views(names) {
    const menu = document.getElementById("view-menu");
    document.getElementById("view-label").hidden = names.length === 0;
    if (menu.dataset.key === names.join()) return;
    menu.dataset.key = names.join();
    menu.textContent = "";
    for (const name of names) menu.append(new Option(name, name, false, name === state.view));
  }

  document.getElementById("view-menu").addEventListener("change", event => {
    state.view = event.target.value;
    if (state.scene) install(state.scene);
  });
  document.getElementById("scale").addEventListener("change", event => { state.scale = parseFloat(event.target.value); });
  const pause = document.getElementById("pause");
  const scrub = document.getElementById("time");
  pause.addEventListener("click", () => {
    state.paused = !state.paused;
    pause.textContent = state.paused ? "play" : "pause";
    state.start = performance.now() - state.time * 1000;
  });
  scrub.addEventListener("input", () => {
    state.time = parseFloat(scrub.value);
    state.start = performance.now() - state.time * 1000;
  });

  // Shadertoy's iMouse: xy the pointer while a button is down, zw where it went down
  // (negative once released), in pixels from the bottom left.
  function mousePixel(event) {
    const box = canvas.getBoundingClientRect();
    return [(event.clientX - box.left) * canvas.width / box.width,
            (box.bottom - event.clientY) * canvas.height / box.height];
  }
  canvas.addEventListener("pointerdown", event => {
    const [x, y] = mousePixel(event);
    state.mouse = [x, y, x, y];
    state.dragging = true;
    canvas.setPointerCapture(event.pointerId);
  });
  canvas.addEventListener("pointermove", event => {
    if (!state.dragging) return;
    const [x, y] = mousePixel(event);
    state.mouse[0] = x; state.mouse[1] = y;
  });
  canvas.addEventListener("pointerup", () => {
    state.dragging = false;
    state.mouse[2] = -Math.abs(state.mouse[2]); state.mouse[3] = -Math.abs(state.mouse[3]);
  });

  // --- textures -------------------------------------------------------------------------------

  const channels = [null, null, null, null];
  [0, 1, 2, 3].forEach(unit => {
    const image = new Image();
    image.onload = () => {
      const texture = gl.createTexture();
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, true);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, image);
      gl.generateMipmap(gl.TEXTURE_2D);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
      channels[unit] = {texture: texture, width: image.width, height: image.height};
    };
    image.src = "/channels/" + unit + ".png";
  });

  // --- frames ---------------------------------------------------------------------------------

  const triangles = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, triangles);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, -1, 1, 1, -1, 1, 1]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  gl.disable(gl.DITHER);

  let counted = 0, since = performance.now();

  function draw(now) {
    requestAnimationFrame(draw);
    const width = Math.max(1, Math.round(canvas.clientWidth * (window.devicePixelRatio || 1) * state.scale));
    const height = Math.max(1, Math.round(canvas.clientHeight * (window.devicePixelRatio || 1) * state.scale));
    if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
    if (!state.program) return;
    if (!state.paused) {
      state.time = (now - state.start) / 1000;
      scrub.value = state.time % 60;
    }
    document.getElementById("time-shown").textContent = state.time.toFixed(2) + " s";
    const delta = Math.max((now - state.last) / 1000, 1e-6);
    state.last = now;
    const at = state.program.locations;
    const set = (name, apply) => { if (at[name]) apply(at[name]); };
    gl.useProgram(state.program.program);
    set("iResolution", l => gl.uniform3f(l, width, height, 1));
    set("iTime", l => gl.uniform1f(l, state.time));
    set("iTimeDelta", l => gl.uniform1f(l, delta));
    set("iFrameRate", l => gl.uniform1f(l, 1 / delta));
    set("iFrame", l => gl.uniform1i(l, state.frame));
    set("iMouse", l => gl.uniform4fv(l, state.mouse));
    const date = new Date();
    set("iDate", l => gl.uniform4f(l, date.getFullYear(), date.getMonth(), date.getDate(),
                                   date.getHours() * 3600 + date.getMinutes() * 60 + date.getSeconds()));
    const resolutions = [];
    channels.forEach((channel, unit) => {
      set("iChannel" + unit, l => gl.uniform1i(l, unit));
      resolutions.push(channel ? channel.width : 0, channel ? channel.height : 0, 1);
    });
    set("iChannelResolution", l => gl.uniform3fv(l, new Float32Array(resolutions)));
    for (const p of state.scene.params) set(p.uniform, l => gl.uniform1f(l, state.params[p.name]));
    gl.viewport(0, 0, width, height);
    gl.drawArrays(gl.TRIANGLES, 0, 6);
    state.frame += 1;
    if (!(state.version in state.drawn)) {
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));  // waits for the frame
      state.drawn[state.version] = Date.now();
    }
    counted += 1;
    if (now - since >= 1000) {
      state.fps = counted * 1000 / (now - since);
      document.getElementById("fps").textContent = state.fps.toFixed(1) + " fps";
      counted = 0; since = now;
    }
  }
  requestAnimationFrame(draw);

  // The picture as numbers, for tools that check what the page draws.
  state.sample = function () {
    const w = canvas.width, h = canvas.height, pixels = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    let r = 0, g = 0, b = 0, lit = 0, digest = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      r += pixels[i]; g += pixels[i + 1]; b += pixels[i + 2];
      if (pixels[i] + pixels[i + 1] + pixels[i + 2] > 30) lit += 1;
      digest = (digest * 31 + pixels[i] * 7 + pixels[i + 1] * 3 + pixels[i + 2]) >>> 0;
    }
    const n = w * h;
    return {version: state.version, width: w, height: h, mean: [r / n, g / n, b / n], lit: lit / n, digest: digest};
  };

  // --- the push channel -----------------------------------------------------------------------

  const status = document.getElementById("status");
  const events = new EventSource("/events");
  events.addEventListener("scene", event => receive(JSON.parse(event.data)));
  events.addEventListener("open", () => { status.textContent = "live"; status.className = ""; });
  events.addEventListener("error", () => { status.textContent = "disconnected: retrying"; status.className = "disconnected"; });
})();
