# A Kubernetes Indexed Job running an experiment spec as N = 16 shards (merge:
# scripts/k8s-study-merge.yaml).
#
#   kubectl apply -f scripts/k8s-study.yaml          # the PVC and the shard Job
#   kubectl wait --for=condition=complete --timeout=24h job/mclab-study
#   kubectl apply -f scripts/k8s-study-merge.yaml     # then the merge
#
# Pod k (JOB_COMPLETION_INDEX = k, from 0) runs shard k+1 of N and writes
# /data/study.parts/part-(k+1)-of-N.json on the shared volume (atomically). A failed or
# evicted pod is retried (backoffLimitPerIndex) and its shard recomputed; a pod whose part
# exists returns at once, so re-applying the Job after an interruption resumes it. The
# merge Job writes /data/study/ exactly as the unsharded `mclab run` would
# (docs/distributed.md). The image needs mclab on PATH and the spec (here baked in at
# /mclab/experiments/); N must equal `completions` in both Jobs.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: mclab-study-data
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: mclab-study
spec:
  completions: 16
  parallelism: 8
  completionMode: Indexed
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: mclab:latest
          env:
            - name: N
              value: "16"
            - name: SPEC
              value: /mclab/experiments/convergence.toml
            - name: RAYON_NUM_THREADS
              value: "2"
          command: ["/bin/sh", "-c"]
          args:
            - mkdir -p /data/study.parts &&
              exec mclab run "$SPEC" --shard "$((JOB_COMPLETION_INDEX + 1))/$N" --out /data/study.parts
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: mclab-study-data
