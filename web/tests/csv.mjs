// trajectory.csv by header name, full precision: {name: [numbers]} (the browser tests' reader).
import fs from 'node:fs';

export function readCsv(file) {
  const [head, ...lines] = fs.readFileSync(file, 'utf8').trim().split('\n');
  const names = head.split(',');
  const cols = Object.fromEntries(names.map((n) => [n, []]));
  for (const l of lines) l.split(',').forEach((v, j) => cols[names[j]].push(Number(v)));
  return cols;
}
