# One shard per completion index; merge afterwards with examples/k8s/merge-job.yaml (or by hand:
#   auger merge /data/shards/* --out /data/results).
# For a GPU node, add `nvidia.com/gpu: 1` under resources.limits and `--backend gpu` to the args.
# The image must contain the auger binary and the sweep file; /data is a shared volume.
# Not tested here: these machines have no Kubernetes.
apiVersion: batch/v1
kind: Job
metadata:
  name: auger-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: auger:latest
          command: ["sh", "-c"]
          args:
            # --resume: a pod that replaces a failed or evicted one continues from its checkpoint.
            - auger sweep /sweeps/spacing.toml --shard ${JOB_COMPLETION_INDEX}/8 --resume --out /data/shards/${JOB_COMPLETION_INDEX}
          resources:
            requests: { cpu: "2", memory: "512Mi" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: auger-data }
