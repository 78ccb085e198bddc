// The parameter form of a planner, generated from GET /api/planners (its dataclass fields).

function control(p) {
  if (p.choices) {
    const sel = document.createElement("select");
    for (const c of p.choices) {
      const opt = new Option(c === null ? "auto" : String(c), c === null ? "" : String(c));
      opt.selected = c === p.default;
      sel.add(opt);
    }
    return sel;
  }
  const input = document.createElement("input");
  if (p.types.length === 1 && p.types[0] === "bool") {
    input.type = "checkbox";
    input.checked = Boolean(p.default);
  } else {
    input.type = "text";
    input.placeholder = p.default === null ? "none" : String(p.default);
  }
  return input;
}

// a decimal number as a person writes it: not hex (Number("0x10") is 16), not "Infinity"
const DECIMAL = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

// the number ``text`` means, or the text itself when it is not a finite decimal number (the
// service then refuses it with a 422 naming the field: 1e999 was sent as null, "use the default")
export function number(text) {
  const t = String(text).trim();
  const v = DECIMAL.test(t) ? Number(t) : NaN;
  return Number.isFinite(v) ? v : t;
}

// an empty box is the service's default (left out of the request), anything else as number() reads it
export function numberOrDefault(text) {
  const t = String(text).trim();
  return t === "" ? undefined : number(t);
}

function parse(text, p) {
  const t = text.trim();
  if (t === "") return undefined;
  if (t.toLowerCase() === "none") return null;
  if (p.types.includes("int") || p.types.includes("float")) return number(t);
  return t;
}

export function buildForm(form, spec, values = {}) {
  form.replaceChildren();
  for (const p of spec.params) {
    const label = document.createElement("label");
    label.title = p.help;
    label.append(p.name);
    const el = control(p);
    el.name = `param-${p.name}`;
    if (p.name in values) {
      if (el.type === "checkbox") el.checked = values[p.name] === true || values[p.name] === "true";
      else if (p.choices) selectChoice(el, values[p.name]);
      else el.value = values[p.name] === null ? "none" : String(values[p.name]);
    }
    label.append(el);
    form.append(label);
  }
}

// the values that differ from the defaults, typed
export function readForm(form, spec) {
  const out = {};
  for (const p of spec.params) {
    const el = form.elements[`param-${p.name}`];
    const v = el.type === "checkbox" ? el.checked : p.choices ? choiceValue(el.value, p) : parse(el.value, p);
    if (v !== undefined && v !== p.default) out[p.name] = v;
  }
  return out;
}

// a value that is not one of the choices (a URL's p.connectivity=5) stays in the select, marked,
// and is sent as typed, so the service's 422 names the field instead of the value being dropped
function selectChoice(sel, value) {
  const text = value === null ? "" : String(value);
  if (![...sel.options].some((o) => o.value === text)) {
    const opt = new Option(`${text} (not a choice)`, text);
    opt.className = "invalid";
    sel.add(opt);
  }
  sel.value = text;
}

function choiceValue(text, p) {
  const c = p.choices.find((c) => (c === null ? "" : String(c)) === text);
  return c !== undefined || text === "" ? c : number(text);
}
