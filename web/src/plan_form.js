// Submitting a plan: pasted or opened from a file, sent as YAML; a plan that
// does not validate is shown at its line and column.
import { json } from './api.js';

export function setUpPlanForm({ onSubmitted }) {
  const text = document.getElementById('plan-text');
  const file = document.getElementById('plan-file');
  const button = document.getElementById('plan-submit');
  const error = document.getElementById('plan-error');

  file.addEventListener('change', async () => {
    if (file.files[0]) text.value = await file.files[0].text();
  });
  button.addEventListener('click', async () => {
    error.hidden = true;
    button.disabled = true;
    try {
      const res = await json('/api/v1/scans', { method: 'POST', body: text.value,
                                                headers: { 'Content-Type': 'application/yaml' } });
      if (res.ok) return onSubmitted(res.body.scans ? res.body.scans[0] : res.body);
      showError(error, text, res.body);
    } catch (e) {
      showError(error, text, { error: `pinholed did not answer: ${e.message}` });
    } finally {
      button.disabled = false;
    }
  });
}

function showError(box, text, body) {
  box.replaceChildren();
  box.hidden = false;
  const line = Number(body.line) || 0;
  const column = Number(body.column) || 0;
  const head = document.createElement('div');
  head.className = 'error-where';
  head.textContent = line ? `line ${line}, column ${column}: ${body.key ? `${body.key} ` : ''}${body.message ?? body.error}`
                          : body.error ?? 'the plan was refused';
  box.append(head);
  if (!line) return;
  // The lines around it, the bad one marked and a caret under its column.
  const lines = text.value.split('\n');
  const pre = document.createElement('pre');
  for (let n = Math.max(1, line - 2); n <= Math.min(lines.length, line + 1); ++n) {
    const row = document.createElement(n === line ? 'mark' : 'span');
    row.textContent = `${String(n).padStart(4)} | ${lines[n - 1]}\n`;
    pre.append(row);
    if (n === line) pre.append(`${' '.repeat(7 + Math.max(0, column - 1))}^\n`);
  }
  box.append(pre);
  // The textarea's cursor on the line, so it can be fixed in place.
  const start = lines.slice(0, line - 1).reduce((sum, l) => sum + l.length + 1, 0);
  text.focus();
  text.setSelectionRange(start + Math.max(0, column - 1), start + (lines[line - 1] ?? '').length);
}
