kind: dem
---
,
